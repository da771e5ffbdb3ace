#!/bin/bash
# One evaluation as a Slurm job array: task I of N runs shard I/N of the trials, with its CPUs as
# threads, into results/paper.shard-I.json. Queue it with slurm-submit.sh, which adds the merge.
# TRIALS overrides the trial count; SHARDS is N when only some of the tasks are queued again (a
# rerun of --array=7 alone is an array of 1). sbatch passes the environment on to the tasks.
#SBATCH --job-name=bc-eval
#SBATCH --array=0-15
#SBATCH --cpus-per-task=8
#SBATCH --time=02:00:00
#SBATCH --output=logs/eval-%A_%a.out
set -euo pipefail
mkdir -p results
balloon eval --scene assets/scenes/paper.yaml --planners naive,ekf,ekf-pf,oracle \
    --trials "${TRIALS:-10000}" --seed 1 --jobs "$SLURM_CPUS_PER_TASK" \
    --shard "$SLURM_ARRAY_TASK_ID/${SHARDS:-$SLURM_ARRAY_TASK_COUNT}" \
    --json "results/paper.shard-$SLURM_ARRAY_TASK_ID.json"
