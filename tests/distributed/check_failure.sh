#!/usr/bin/env bash
# A rank that dies or hangs after its first gradient all-reduce: the other rank must fail by itself
# within the timeout (well before the launcher's grace period would stop it), with a message naming
# the missing rank, and the launch must exit non-zero naming the first rank that failed.
# Usage: check_failure.sh DIST_WORKER WORK_DIR
set -uo pipefail
worker=$1 work=$2
rm -rf "$work"
mkdir -p "$work"
status=0
# expect NAME TIMEOUT_MS GRACE_MS MAX_SECONDS WORKER_ARGS... -- PATTERNS...
expect() {
  local name=$1 timeout=$2 grace=$3 max=$4
  shift 4
  local args=()
  while [[ $1 != -- ]]; do args+=("$1"); shift; done
  shift
  local t0=$SECONDS rc=0
  "$worker" train --out "$work" --nproc 2 --steps 6 --timeout-ms "$timeout" --grace-ms "$grace" "${args[@]}" \
    > "$work/$name.log" 2>&1 || rc=$?
  local took=$((SECONDS - t0))
  cat "$work/$name.log"
  if ((rc == 0)); then echo "check_failure $name: FAILED: the launch exited with 0"; status=1; fi
  if ((took > max)); then echo "check_failure $name: FAILED: took $took s > $max s"; status=1; fi
  for p in "$@"; do
    grep -Eq "$p" "$work/$name.log" || { echo "check_failure $name: FAILED: no line matches '$p'"; status=1; }
  done
  echo "check_failure $name: exit $rc after $took s"
}
# Rank 1 is killed: rank 0's next all-reduce sees the closed connection (no wait for the timeout,
# nor for the 60 s grace: the launch ends when rank 0 stops by itself).
expect kill 5000 60000 30 --fail-rank 1 --fail-how kill -- \
  'all_reduce failed on rank 0 of 2 .*rank 1 did not reach collective call' \
  'worker rank 1 of 2 \(pid [0-9]+\) was killed by signal 9.*the other workers stopped'
# Rank 1 hangs: rank 0 gives up after the 3 s timeout, then the launcher stops rank 1 after 1 s.
expect hang 3000 1000 30 --fail-rank 1 --fail-how hang -- \
  'all_reduce failed on rank 0 of 2 .*timeout 3000 ms.*rank 1 did not reach collective call' \
  'worker rank 0 of 2 \(pid [0-9]+\) exited with status 1; the other workers did not stop'
# Rank 0, which serves the rendezvous store, is killed: rank 1 names it.
expect kill-store 5000 60000 30 --fail-rank 0 --fail-how kill -- \
  'failed on rank 1 of 2 .*rank 0 \(which serves it\) is gone' \
  'worker rank 0 of 2 \(pid [0-9]+\) was killed by signal 9.*the other workers stopped'
((status == 0)) && echo "check_failure: ok"
exit $status
