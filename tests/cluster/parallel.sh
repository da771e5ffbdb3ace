#!/usr/bin/env bash
# The GNU parallel recipes of docs/evaluation.md run for real: examples/cluster/eval-parallel.sh, 4
# shards of a small evaluation 2 at a time, and eval-parallel-hosts.sh over ssh on two hosts that
# are this machine (an sshd of the test's own on 127.0.0.1, lib.sh), into a remote folder and back.
# Checks every shard and that each merged JSON equals the same evaluation run unsharded (timing
# fields aside); stops the sshd, on failure too. Needs the cluster group of scripts/setup.
# Usage: tests/cluster/parallel.sh [BALLOON]    (default build/release/app/balloon)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
. "$repo/tests/cluster/lib.sh"

balloon=$(realpath "${1:-$repo/build/release/app/balloon}")
[ -x "$balloon" ] || die "$balloon: not found (cmake --build build/release --target balloon)"
need parallel jq ssh ssh-keygen rsync
check_docs_show examples/cluster/eval-parallel.sh
check_docs_show examples/cluster/eval-parallel-hosts.sh

trials=10 shards=4 planners=4
tmp=$(mktemp -d -t bc-parallel.XXXXXX)
finish() {
  local rc=$?
  [ -z "$sshd_pid" ] || stop_pid "$sshd_pid"
  if [ $rc -eq 0 ]; then rm -rf "$tmp"; else say "kept $tmp"; fi
}
trap finish EXIT
trap 'exit 130' INT TERM

mkdir "$tmp/work"
ln -s "$repo/assets" "$tmp/work/assets"
cd "$tmp/work"
PATH=$(dirname "$balloon"):$PATH
N=$shards P=2 TRIALS=$trials "$repo/examples/cluster/eval-parallel.sh" >"$tmp/recipe.log" 2>&1 ||
  { cat "$tmp/recipe.log" >&2; die "examples/cluster/eval-parallel.sh failed"; }
balloon eval --scene assets/scenes/gusty.yaml --trials $trials --seed 1 --jobs 2 \
  --json "$tmp/reference.json" >"$tmp/reference.log" 2>&1 ||
  { cat "$tmp/reference.log" >&2; die "the unsharded evaluation failed"; }

for ((i = 0; i < shards; i++)); do check_shard "out/gusty.shard-$i.json" $i $shards $trials; done
check_merge_equals_unsharded out/gusty.json "$tmp/reference.json" $trials $planners $shards
[ "$(head -c 4 out/gusty.png | tail -c 3)" = PNG ] || die "out/gusty.png: not a PNG"
say "parallel: one machine passed after $SECONDS s; now over ssh"

start_sshd "$tmp/ssh" "$(dirname "$balloon")"
mkdir "$tmp/remote" "$tmp/hosts"
ln -s "$repo/assets" "$tmp/remote/assets"
cd "$tmp/hosts"
HOSTS=2/bc-host1,2/bc-host2 WORKDIR=$tmp/remote N=$shards TRIALS=$trials \
  PARALLEL_SSH="ssh -F $tmp/ssh/config" "$repo/examples/cluster/eval-parallel-hosts.sh" \
  >"$tmp/hosts.log" 2>&1 ||
  { cat "$tmp/hosts.log" >&2; die "examples/cluster/eval-parallel-hosts.sh failed"; }
for ((i = 0; i < shards; i++)); do
  # Written on the remote side, and brought back whole.
  cmp "$tmp/remote/out/gusty.shard-$i.json" "out/gusty.shard-$i.json" || die "shard $i: not brought back"
  check_shard "out/gusty.shard-$i.json" $i $shards $trials
done
check_merge_equals_unsharded out/gusty.json "$tmp/reference.json" $trials $planners $shards
[ "$(grep -c '^Accepted publickey' "$tmp/ssh/sshd.log")" -ge $shards ] ||
  die "fewer than $shards ssh sessions in $tmp/ssh/sshd.log"
stop_pid "$sshd_pid"
! kill -0 "$sshd_pid" 2>/dev/null || die "sshd $sshd_pid still runs"
say "parallel: passed in $SECONDS s (each merge of $shards shards = unsharded run; sshd stopped)"
