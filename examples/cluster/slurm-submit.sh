#!/bin/bash
# Queues the job array of eval-array.sh and, after it, the merge of its shards into results/paper.json,
# .csv and .png, which runs only if every task succeeded. Prints the two job ids.
# Run it where assets/ is (the jobs run in this directory). Options go to the array's sbatch and
# override the script's #SBATCH lines: slurm-submit.sh --array=0-3 --cpus-per-task=2
# To rerun a task that failed, and then the merge: SHARDS=16 slurm-submit.sh --array=7
set -euo pipefail
# Slurm does not create the directory of --output: without it every task fails before it starts.
mkdir -p logs results
jid=$(sbatch --parsable "$@" "$(dirname "$0")/eval-array.sh")
mid=$(sbatch --parsable --dependency=afterok:"$jid" --job-name=bc-eval-merge \
    --output=logs/eval-merge-%j.out --wrap "balloon eval merge results/paper.shard-*.json \
    --json results/paper.json --csv results/paper.csv --plot results/paper.png")
echo "$jid $mid"
