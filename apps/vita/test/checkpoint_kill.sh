#!/usr/bin/env bash
# `vita train` killed (SIGKILL) right after any of its checkpoint writes leaves a run folder that
# `--resume` continues, and ends with the same last.pt and best.pt, byte for byte, as the run that
# was not killed. The kill lands exactly after the write through an LD_PRELOAD shim of rename(2)
# (kill_at_rename.cpp): at the end of an epoch last.pt and best.pt are written milliseconds apart.
#   checkpoint_kill.sh VITA KILL_AT_RENAME_SO WORK
set -euo pipefail
vita=$1 shim=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
# 4 training images in batches of 2: two steps per epoch; two epochs, each validated on 2 images
"$vita" synth --out "$work/data" --scenes 8 --size 64 --seed 3 --split-fractions 0.5,0.25,0.25 --contact-sheet 0 >/dev/null
{ cat "$(dirname "${BASH_SOURCE[0]}")/micro-model.yaml"; echo 'train: {epochs: 2, batch_size: 2, log_every: 1, seed: 5, warmup_steps: 1}'; } > "$work/micro.yaml"
train() {
  "$vita" train --config a5-vita-cpu --config "$work/micro.yaml" --data "$work/data" --threads 1 --workers 1 "$@"
}
train --out "$work/straight" >/dev/null
# the writes of the straight run: last.pt and best.pt after epoch 1, last.pt after epoch 2
for point in last.pt:1 best.pt:1 last.pt:2; do
  name=${point%:*} count=${point#*:}
  out="$work/killed-$name-$count"
  set +e
  VITA_KILL_AT=$name VITA_KILL_AT_COUNT=$count LD_PRELOAD=$shim train --out "$out" >/dev/null 2>"$out.err"
  rc=$?
  set -e
  if [ "$rc" -ne 137 ] || ! grep -q "SIGKILL after the write of" "$out.err"; then
    echo "FAIL: the run was not killed after write $count of $name (status $rc)" >&2; cat "$out.err" >&2; exit 1
  fi
  if ! "$vita" train --out "$out" --data "$work/data" --resume --threads 1 --workers 1 >/dev/null 2>"$out.resume.err"; then
    echo "FAIL: killed after write $count of $name, the run does not resume:" >&2; cat "$out.resume.err" >&2; exit 1
  fi
  for f in last.pt best.pt; do
    cmp "$work/straight/$f" "$out/$f" || { echo "FAIL: killed after write $count of $name: $f differs" >&2; exit 1; }
  done
  echo "ok: killed after write $count of $name, resumed to the straight run's last.pt and best.pt"
done
