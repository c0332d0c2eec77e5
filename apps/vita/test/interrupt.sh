# Sourced by the shell tests of the training commands (train_eval.sh, sam2_pretrain.sh).
# interrupt_when PATTERN FILE PID LOG: waits (up to 2 min) until FILE matches PATTERN, sends SIGINT
# to PID (the training program itself, not a shell around it) and requires what Ctrl-C must give:
# exit status 130 and "interrupted at step" in LOG, the program's output.
interrupt_when() {
  local pattern=$1 file=$2 pid=$3 log=$4 rc
  for _ in $(seq 2400); do
    grep -q -- "$pattern" "$file" 2>/dev/null && break
    sleep 0.05
  done
  kill -INT "$pid"
  set +e
  wait "$pid"
  rc=$?
  set -e
  if [ "$rc" -ne 130 ]; then echo "SIGINT: exit status $rc, expected 130" >&2; cat "$log" >&2; exit 1; fi
  grep -q "interrupted at step" "$log"
}
