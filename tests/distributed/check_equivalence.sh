#!/usr/bin/env bash
# Data-parallel equivalence: K steps of the same global batch on 1 process and on 2 Gloo ranks
# (TCPStore, then FileStore rendezvous) must give weights within 1e-5 (float32), bit-identical
# on the two ranks, the same all-reduced confusion counts, and weights that training did change;
# the workers run under the program's own name.
# Usage: check_equivalence.sh DIST_WORKER WORK_DIR
set -euo pipefail
worker=$1 work=$2
rm -rf "$work"
mkdir -p "$work/one" "$work/two" "$work/file"
common=(--steps 8 --global-batch 8 --samples 48 --seed 3 --timeout-ms 30000)
"$worker" train --out "$work/one" --nproc 1 "${common[@]}"
"$worker" train --out "$work/two" --nproc 2 "${common[@]}" | tee "$work/two.log"
# the workers carry the program's name in ps and top (the launcher executes its resolved path, not /proc/self/exe)
grep -q "rank 1 of 2 runs as 'dist_worker'" "$work/two.log"
"$worker" train --out "$work/file" --nproc 2 --store "file:$work/file/store" "${common[@]}"
cmp() { "$worker" compare "$@"; }
cmp "$work/one/initial.rank0.npy" "$work/one/weights.rank0.npy" --differ-by 1e-2   # the steps did something
cmp "$work/two/initial.rank1.npy" "$work/two/initial.rank0.npy" --tolerance 0      # rank 0's initial weights everywhere
cmp "$work/one/initial.rank0.npy" "$work/two/initial.rank0.npy" --tolerance 0      # the same start as one process
cmp "$work/two/weights.rank0.npy" "$work/two/weights.rank1.npy" --tolerance 0      # the ranks agree to the bit
cmp "$work/one/weights.rank0.npy" "$work/two/weights.rank0.npy" --tolerance 1e-5   # = one process, global batch
cmp "$work/one/confusion.npy" "$work/two/confusion.npy" --tolerance 0              # sharded evaluation is exact
cmp "$work/two/weights.rank0.npy" "$work/file/weights.rank0.npy" --tolerance 0     # FileStore: the same run
cmp "$work/file/weights.rank0.npy" "$work/file/weights.rank1.npy" --tolerance 0
echo "check_equivalence: ok"
