#!/bin/bash
# The evaluation of eval-parallel.sh across machines: GNU parallel runs each shard over ssh on one of
# HOSTS (its --sshlogin list: 8/host1,8/host2 runs 8 at a time on each), in WORKDIR there (relative to
# the remote home: a checkout with the same build of balloon on the PATH), brings the shard files
# back and merges them here into out/gusty.json and out/gusty.png.
# HOSTS=8/host1,8/host2 N=16 TRIALS=2000 eval-parallel-hosts.sh
set -euo pipefail
: "${HOSTS:?set HOSTS to the --sshlogin list of GNU parallel, e.g. HOSTS=8/host1,8/host2}"
N=${N:-16} TRIALS=${TRIALS:-2000} WORKDIR=${WORKDIR:-balloon-catch}
mkdir -p out
# balloon eval refuses an output in a missing folder: create out/ on the remote side too.
parallel -S "$HOSTS" --workdir "$WORKDIR" --return out/gusty.shard-{}.json \
    "mkdir -p out && balloon eval --scene assets/scenes/gusty.yaml --trials $TRIALS --seed 1 \
    --jobs 1 --shard {}/$N --json out/gusty.shard-{}.json" ::: $(seq 0 $((N - 1)))
balloon eval merge out/gusty.shard-*.json --json out/gusty.json --plot out/gusty.png
