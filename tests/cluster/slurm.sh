#!/usr/bin/env bash
# The Slurm recipe of docs/evaluation.md (examples/cluster/slurm-submit.sh and eval-array.sh) on a
# real Slurm cluster: one node on this machine, started here in a temporary folder (lib.sh). Queues
# the array as 4 shards of a small evaluation, waits for the merge the recipe queues after it, and
# checks every task, every shard and that the merged JSON equals the same evaluation run unsharded
# (timing fields aside); then reruns one task alone as the docs say and merges again. Stops every
# daemon it started, on failure too. Needs the cluster group of scripts/setup and root (slurmd
# starts the jobs).
# Usage: tests/cluster/slurm.sh [BALLOON]    (default build/release/app/balloon)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
. "$repo/tests/cluster/lib.sh"

balloon=$(realpath "${1:-$repo/build/release/app/balloon}")
[ -x "$balloon" ] || die "$balloon: not found (cmake --build build/release --target balloon)"
need slurmctld slurmd sbatch scontrol squeue sinfo scancel munged mungekey munge unmunge jq
check_docs_show examples/cluster/eval-array.sh
check_docs_show examples/cluster/slurm-submit.sh

trials=10 shards=4 planners=4
tmp=$(mktemp -d -t bc-slurm.XXXXXX)
chmod 755 "$tmp" # for munged's socket (start_slurm)
finish() {
  local rc=$?
  [ $rc -eq 0 ] || tail -n 20 "$tmp"/work/logs/* 2>/dev/null >&2 || true
  stop_slurm
  if [ $rc -eq 0 ]; then rm -rf "$tmp"; else say "kept $tmp (the daemons' logs in cluster/log)"; fi
}
trap finish EXIT
trap 'exit 130' INT TERM

start_slurm "$tmp/cluster"
say "slurm: a node of $(nproc) CPUs up after $SECONDS s; queueing $shards shards of $trials trials"

# The jobs run where they are queued: a folder with the scenes and balloon on the PATH, as a user's.
mkdir "$tmp/work"
ln -s "$repo/assets" "$tmp/work/assets"
cd "$tmp/work"
PATH=$(dirname "$balloon"):$PATH
ids=$(TRIALS=$trials "$repo/examples/cluster/slurm-submit.sh" --array=0-$((shards - 1)) --cpus-per-task=1)
read -r jid mid <<<"$ids"

# The same evaluation unsharded, while the cluster works.
balloon eval --scene assets/scenes/paper.yaml --planners naive,ekf,ekf-pf,oracle --trials $trials \
  --seed 1 --jobs 2 --json "$tmp/reference.json" >"$tmp/reference.log" 2>&1 ||
  { cat "$tmp/reference.log" >&2; die "the unsharded evaluation failed"; }

wait_job "$mid" 120
[ "$(job_states "$jid" | grep -c '^COMPLETED 0:0$')" = $shards ] ||
  die "array job $jid: not $shards tasks completed with exit 0: $(job_states "$jid" | tr '\n' ' ')"
[ "$(job_states "$mid")" = "COMPLETED 0:0" ] || die "merge job $mid: $(job_states "$mid")"
for ((i = 0; i < shards; i++)); do
  [ -f "logs/eval-${jid}_$i.out" ] || die "no log of array task ${jid}_$i"
  check_shard "results/paper.shard-$i.json" $i $shards $trials
done
check_merge_equals_unsharded results/paper.json "$tmp/reference.json" $trials $planners $shards
[ "$(wc -l <results/paper.csv)" = $((1 + trials * planners)) ] || die "results/paper.csv: not one row per episode"
[ "$(head -c 4 results/paper.png | tail -c 3)" = PNG ] || die "results/paper.png: not a PNG"

say "slurm: the array and its merge passed after $SECONDS s; now a rerun of one task"
# The recovery the docs give for a lost task: shard 2 gone before the merge ran, queued again alone
# with the number of shards, and the merge after it.
rm results/paper.shard-2.json results/paper.json results/paper.csv results/paper.png
ids=$(SHARDS=$shards TRIALS=$trials "$repo/examples/cluster/slurm-submit.sh" --array=2 --cpus-per-task=1)
read -r jid mid <<<"$ids"
wait_job "$mid" 120
[ "$(job_states "$jid")" = "COMPLETED 0:0" ] || die "rerun of task 2, job $jid: $(job_states "$jid")"
[ "$(job_states "$mid")" = "COMPLETED 0:0" ] || die "merge job $mid after the rerun: $(job_states "$mid")"
check_shard results/paper.shard-2.json 2 $shards $trials
check_merge_equals_unsharded results/paper.json "$tmp/reference.json" $trials $planners $shards

stop_slurm
check_slurm_stopped
say "slurm: passed in $SECONDS s (merged $shards shards = unsharded run; every daemon stopped)"
