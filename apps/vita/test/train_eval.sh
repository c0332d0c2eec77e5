#!/usr/bin/env bash
# End to end: `vita train` and `vita eval` on a tiny synthetic dataset with a micro model.
#   train_eval.sh VITA WORK
# 1. a run writes best.pt, last.pt, run.json, metrics.jsonl, loss_curves.png; `vita eval` writes a
#    report whose values lie in [0, 1] for every test split;
# 2. a run stopped by --max-steps and resumed ends with the same last.pt, byte for byte, as the
#    uninterrupted run; so does a run killed with SIGKILL mid-epoch and resumed (one thread), and
#    one stopped by SIGINT (Ctrl-C: exit status 130 after writing last.pt);
# 3. two processes (--nproc-per-node 2, Gloo) end with the single-process weights within 5e-4,
#    also when stopped and resumed as one process;
# 4. broken data (a corrupt image) fails before training with the file named;
# 5. `vita diversity` compares two strategies' token and variance maps and refuses a one-token model.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/interrupt.sh"
vita=$1
work=$2
rm -rf "$work"
mkdir -p "$work"
"$vita" synth --out "$work/data" --scenes 14 --size 64 --seed 2 --split-fractions 0.5,0.15,0.15,0.2 --contact-sheet 0 >/dev/null
{ cat "$(dirname "${BASH_SOURCE[0]}")/micro-model.yaml"; echo 'train: {epochs: 2, batch_size: 2, log_every: 1, seed: 5, warmup_steps: 1, lr: {encoder: 1.0e-3, decoder: 1.0e-3, geometric: 1.0e-3}}'; } > "$work/micro.yaml"
cat > "$work/kill.yaml" <<'YAML'
train: {epochs: 12, checkpoint_every: 1}
YAML
# train DATA OUT [OPTIONS…]
train() {
  local data=$1 out=$2
  shift 2
  "$vita" train --config a5-vita-cpu --config "$work/micro.yaml" --data "$data" --out "$out" --threads 1 --workers 1 "$@"
}

train "$work/data" "$work/run" | tee "$work/train.log"
for f in best.pt last.pt run.json metrics.jsonl loss_curves.png; do test -s "$work/run/$f"; done
grep -q "validation after epoch 2" "$work/train.log"
"$vita" eval --model "$work/run/best.pt" --data "$work/data" --out "$work/eval" --threads 1 --workers 1 --panels 1
python3 - "$work/eval/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["threshold"] == 0.5
assert set(r["domains"]) == {"test", "test-snow", "test-park"}, r["domains"].keys()
for name, d in list(r["domains"].items()) + [("mean", r["mean"])]:
    for k in ("iou", "precision", "recall", "ap"):
        assert 0 <= d[k] <= 1, (name, k, d[k])
        assert 0 <= d["semantic_only"][k] <= 1, (name, k)
for d in r["domains"].values():
    c = d["counts"]
    assert d["images"] > 0 and c["tp"] + c["fp"] + c["fn"] + c["tn"] > 0
    assert abs(d["iou"] - c["tp"] / max(1, c["tp"] + c["fp"] + c["fn"])) < 1e-12
print("report ok:", {k: round(v["iou"], 3) for k, v in r["domains"].items()})
PY
test -s "$work/eval/report.md" && test -s "$work/eval/pr_curves.png" && ls "$work/eval/panels" | grep -q png

# On-the-fly corruptions: a domain "test-C" averaging the corruption-severity pairs, each pair reported.
"$vita" eval --model "$work/run/best.pt" --data "$work/data" --split test --out "$work/eval-c" --threads 1 --workers 1 \
  --panels 0 --corruptions gaussian_noise,contrast --severities 1,5
test -s "$work/eval-c/corruptions.md" && test -s "$work/eval-c/corruption_severity.png"
python3 - "$work/eval-c/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
c, pairs = r["domains"]["test-C"], r["corruptions"]["test"]
assert c["pairs"] == 4 and set(pairs) == {"gaussian_noise", "contrast"}, r["corruptions"]
values = [pairs[n][k]["iou"] for n in pairs for k in ("1", "5")]
assert abs(c["iou"] - sum(values) / 4) < 1e-12, (c["iou"], values)
# the corrupted images reach the model: the semantic AP under the strongest contrast loss differs
assert pairs["contrast"]["5"] != pairs["contrast"]["1"], pairs["contrast"]
print("corruptions ok:", c["iou"])
PY

# Fig. 4 (vita diversity): the PDT run against the same model trained 2 steps with WTA over SAM2's
# mask loss; both see the same labels, so the band and elsewhere pixel counts agree; a model with
# one semantic token is refused by name.
examples=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../../examples/ablations" && pwd)
train "$work/data" "$work/wta" --config "$examples/diversity-wta.yaml" --max-steps 2 >/dev/null
"$vita" diversity --model PDT="$work/run/best.pt" --model WTA="$work/wta/last.pt" --data "$work/data" --split test \
  --out "$work/diversity" --images 1 --band 2 --threads 1 --workers 1 | tee "$work/diversity.log"
ls "$work/diversity" | grep -q "^diversity_.*png$" && test -s "$work/diversity/diversity.md"
python3 - "$work/diversity/diversity.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["split"] == "test" and r["band_width"] == 2 and [m["name"] for m in r["models"]] == ["PDT", "WTA"], r
a, b = r["models"]
assert a["band_pixels"] == b["band_pixels"] > 0 and a["elsewhere_pixels"] == b["elsewhere_pixels"] > 0
for m in r["models"]:
    assert m["tokens"] == 3 and len(m["token_mean"]) == 3 and all(0 <= v <= 1 for v in m["token_mean"]), m
    assert 0 <= m["variance_band"] <= 0.25 and 0 <= m["variance_elsewhere"] <= 0.25, m
    assert m["ratio"] is None or abs(m["ratio"] - m["variance_band"] / m["variance_elsewhere"]) < 1e-9, m
# the two strategies trained different weights: different variance
assert a["variance_band"] != b["variance_band"], (a, b)
print("diversity ok")
PY
"$vita" train --config a1-genie-cpu --config "$work/micro.yaml" --data "$work/data" --out "$work/one-token" \
  --max-steps 1 --threads 1 --workers 1 >/dev/null
if "$vita" diversity --model PDT="$work/run/best.pt" --model A1="$work/one-token/last.pt" --data "$work/data" \
  --split test --out "$work/diversity-a1" 2> "$work/diversity-a1.err"; then
  echo "a one-token model was accepted" >&2; exit 1
fi
grep -q "A1 (.*) has 1 semantic token" "$work/diversity-a1.err"

# Stopped by --max-steps, resumed: the same weights and optimiser state as the straight run.
train "$work/data" "$work/stopped" --max-steps 3 >/dev/null
"$vita" train --out "$work/stopped" --data "$work/data" --resume --max-steps 0 --threads 1 --workers 1 >/dev/null
cmp "$work/run/last.pt" "$work/stopped/last.pt"

# Killed mid-epoch with SIGKILL (a checkpoint after every step), resumed: the same last.pt as a
# straight run of that configuration.
train "$work/data" "$work/straight" --config "$work/kill.yaml" >/dev/null
"$vita" train --config a5-vita-cpu --config "$work/micro.yaml" --config "$work/kill.yaml" --data "$work/data" \
  --out "$work/killed" --threads 1 --workers 1 > "$work/killed.log" &
pid=$!  # vita itself, not a subshell: SIGKILL must reach the trainer
for _ in $(seq 1200); do
  grep -q " step 8/" "$work/killed.log" 2>/dev/null && break
  sleep 0.05
done
kill -9 "$pid"
wait "$pid" 2>/dev/null || true
if grep -q "done in" "$work/killed.log"; then echo "the run ended before it was killed" >&2; exit 1; fi
"$vita" train --out "$work/killed" --data "$work/data" --resume --threads 1 --workers 1 >/dev/null
cmp "$work/straight/last.pt" "$work/killed/last.pt"

# Ctrl-C (SIGINT) mid-epoch: a checkpoint at the step boundary, exit status 130, and --resume ends
# with the straight run's last.pt.
"$vita" train --config a5-vita-cpu --config "$work/micro.yaml" --config "$work/kill.yaml" --data "$work/data" \
  --out "$work/interrupted" --threads 1 --workers 1 > "$work/interrupted.log" &
interrupt_when " step 5/" "$work/interrupted.log" $! "$work/interrupted.log"
"$vita" train --out "$work/interrupted" --data "$work/data" --resume --threads 1 --workers 1 >/dev/null
cmp "$work/straight/last.pt" "$work/interrupted/last.pt"

# Two processes (Gloo on loopback, each a strided shard of the global batch, gradients averaged):
# the same weights and AdamW moments as the single-process run within 5e-4 (the gradients differ
# only in summation order; AdamW's division by sqrt(v) magnifies that in weights whose gradient is
# nearly 0: 7e-5 to 1.1e-4 after 6 steps here; plain SGD stays within 3e-8, tests/distributed).
train "$work/data" "$work/ddp" --nproc-per-node 2 > "$work/ddp.log"
grep -q "rank 0 of 2 (gloo)" "$work/ddp.log"
python3 - "$work/run/last.pt" "$work/ddp/last.pt" <<'PY'
import array, math, sys, zipfile
a, b = zipfile.ZipFile(sys.argv[1]), zipfile.ZipFile(sys.argv[2])
records = lambda z: {n.split("/", 1)[1]: z.read(n) for n in z.namelist() if "/data/" in n}
ra, rb = records(a), records(b)
assert ra.keys() == rb.keys()
worst = 0.0
for k in ra:
    if len(ra[k]) % 4 == 0 and len(ra[k]) == len(rb[k]):
        x, y = array.array("f", ra[k]), array.array("f", rb[k])
        if all(math.isfinite(v) for v in x):
            worst = max([worst] + [abs(u - v) for u, v in zip(x, y)])
assert worst < 5e-4, worst  # float summation order, amplified by AdamW's normalisation (SGD: ~3e-8, tests/distributed)
print("2 processes vs 1: largest difference", worst)
PY

# A 2-process run stopped after 3 steps and resumed as 1 process: the checkpoint holds the global
# step and data position, not per-rank state, so it ends where the single-process run ends.
train "$work/data" "$work/ddp-stop" --nproc-per-node 2 --max-steps 3 > /dev/null
"$vita" train --out "$work/ddp-stop" --data "$work/data" --resume --max-steps 0 --threads 1 --workers 1 > /dev/null
python3 - "$work/run/last.pt" "$work/ddp-stop/last.pt" <<'PY'
import array, math, sys, zipfile
a, b = zipfile.ZipFile(sys.argv[1]), zipfile.ZipFile(sys.argv[2])
records = lambda z: {n.split("/", 1)[1]: z.read(n) for n in z.namelist() if "/data/" in n}
ra, rb = records(a), records(b)
assert ra.keys() == rb.keys()
worst = max(abs(u - v) for k in ra for u, v in zip(array.array("f", ra[k]), array.array("f", rb[k]))
            if len(ra[k]) % 4 == 0 and math.isfinite(u))
assert worst < 5e-4, worst
print("2 processes, resumed as 1: largest difference", worst)
PY

# A configuration with geometric tokens on data without teacher depth fails before training.
mkdir -p "$work/nodepth/train"
cp -r "$work/data/train/images" "$work/nodepth/train/images"
cp -r "$work/data/train/traversable" "$work/nodepth/train/labels"
if train "$work/nodepth" "$work/nodepth-run" --val-split none 2> "$work/nodepth.err"; then exit 1; fi
grep -qi "depth" "$work/nodepth.err"
test ! -e "$work/nodepth-run/last.pt"

# Broken data fails before training, naming the file.
cp -r "$work/data" "$work/broken"
first=$(ls "$work/broken/train/images" | head -1)
echo "not a png" > "$work/broken/train/images/$first"
if train "$work/broken" "$work/broken-run" 2> "$work/broken.err"; then exit 1; fi
grep -q "$first" "$work/broken.err"
test ! -e "$work/broken-run/last.pt"
echo "train/eval end to end: ok"
