#!/usr/bin/env bash
# Data-parallel scaling on one machine: images/s of the small classifier of
# tests/distributed/dist_worker.cpp (conv 3x3 1->WIDTH, MLP) with 1 and 2 Gloo processes on
# 127.0.0.1, the same global batch, and the gradient all-reduce time per step (rank 0); then the
# bytes and buckets a step of the a5-vita B+ model all-reduces. Results: docs/performance.md.
# Usage: bench/distributed_scaling.sh [BUILD_DIR [ROUNDS]]   (after: cmake --build BUILD_DIR --target dist_worker)
# ROUNDS (default 1): how many times to run 1 then 2 processes; each line names its round.
set -euo pipefail
build=${1:-build/release}
rounds=${2:-1}
worker=$build/tests/distributed/dist_worker
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
args=(--steps 21 --global-batch 64 --samples 1344 --side 32 --width 32 --hidden 512 --seed 1 --bench)
cores=$(nproc)
for ((round = 1; round <= rounds; round++)); do
  for n in 1 2; do
    # The same total of intra-op threads in both runs: cores for one process, cores/2 for each of two.
    OMP_NUM_THREADS=$((cores / n > 0 ? cores / n : 1)) "$worker" train --out "$work" --nproc "$n" "${args[@]}" | grep bench \
      | sed "s/^/round $round, $n process(es): /"
  done
done
"$worker" buckets --bucket-mb 25
"$worker" buckets --bucket-mb 100
