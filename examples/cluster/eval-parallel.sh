#!/bin/bash
# One evaluation on this machine with GNU parallel: N shards, P at a time with 1 thread each, then
# merged into out/gusty.json and out/gusty.png. Run it where assets/ is.
# N, P and TRIALS override the defaults: N=16 P=8 TRIALS=5000 eval-parallel.sh
set -euo pipefail
N=${N:-8} P=${P:-4} TRIALS=${TRIALS:-2000}
mkdir -p out
parallel -j "$P" balloon eval --scene assets/scenes/gusty.yaml --trials "$TRIALS" --seed 1 --jobs 1 \
    --shard {}/"$N" --json out/gusty.shard-{}.json ::: $(seq 0 $((N - 1)))
balloon eval merge out/gusty.shard-*.json --json out/gusty.json --plot out/gusty.png
