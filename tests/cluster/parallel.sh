#!/usr/bin/env bash
# The GNU parallel recipe of docs/evaluation.md (examples/cluster/eval-parallel.sh) run for real:
# 4 shards of a small evaluation, 2 at a time, merged; checks every shard and that the merged JSON
# equals the same evaluation run unsharded (timing fields aside). Needs the cluster group of
# scripts/setup.
# Usage: tests/cluster/parallel.sh [BALLOON]    (default build/release/app/balloon)
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
. "$repo/tests/cluster/lib.sh"

balloon=$(realpath "${1:-$repo/build/release/app/balloon}")
[ -x "$balloon" ] || die "$balloon: not found (cmake --build build/release --target balloon)"
need parallel jq
check_docs_show examples/cluster/eval-parallel.sh

trials=10 shards=4 planners=4
tmp=$(mktemp -d -t bc-parallel.XXXXXX)
finish() {
  local rc=$?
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
say "parallel: passed in $SECONDS s (merged $shards shards = unsharded run)"
