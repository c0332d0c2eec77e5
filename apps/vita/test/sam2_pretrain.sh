#!/usr/bin/env bash
# End to end: `vita sam2 pretrain` on a micro SAM2 (64 x 64, d_model 32) written in the official
# config layout.
#   sam2_pretrain.sh VITA WORK MICRO_YAML
# 1. a run writes sam2.pt ({"model": ...} with the image model's keys and the video-only ones),
#    sam2.yaml, eval.json/eval.md (untrained and pretrained rows for every biome), metrics.jsonl,
#    loss_curves.png and contact_sheet.png; `vita sam2 predict` loads sam2.pt strictly with
#    sam2.yaml, and `vita model init --init sam2.pt` initialises a ViTA model of that trunk from it;
# 2. the same seed gives the same sam2.pt, byte for byte; a run stopped by SIGINT (exit status 130
#    after writing last.pt) and resumed ends with the same sam2.pt;
# 3. a second run into the same folder is refused without --resume;
# 4. OpenBLAS computes on one thread unless OPENBLAS_NUM_THREADS says otherwise, and the log says so.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/interrupt.sh"
vita=$1
work=$2
micro=$3
rm -rf "$work"
mkdir -p "$work"
# The micro model: the main job's foundation config (examples/ablations/sam2-micro.yaml) shrunk.
sed -e 's/embed_dim: 48/embed_dim: 16/' -e 's/num_pos_feats: 128/num_pos_feats: 32/' -e 's/d_model: 128/d_model: 32/g' \
    -e 's/embedding_dim: 128/embedding_dim: 32/' -e 's/in_dim: 128/in_dim: 32/' -e 's/embed_dim: 128/embed_dim: 32/' \
    -e 's/dim: 128/dim: 32/' -e 's/backbone_channel_list: \[384, 192, 96, 48\]/backbone_channel_list: [128, 64, 32, 16]/' \
    -e 's/image_size: 128/image_size: 64/' -e 's/feat_sizes: \[8, 8\]/feat_sizes: [4, 4]/' "$micro" > "$work/micro.yaml"
grep -q "d_model: 32" "$work/micro.yaml"
steps=6
evals=1
exec_pretrain=0
pretrain() {  # with exec_pretrain=1 (in a subshell) the program replaces the shell, so that $! is its pid
  local run=()
  ((exec_pretrain)) && run=(exec)
  "${run[@]}" "$vita" sam2 pretrain --config "$work/micro.yaml" --steps "$steps" --warmup 1 --batch-size 2 --masks-per-image 3 \
    --corrections 1 --mask-only 1 --eval-scenes "$evals" --log-every 1 --threads 1 --seed 4 "$@"
}

(unset OPENBLAS_NUM_THREADS; pretrain --out "$work/run") > "$work/run.log"
for f in sam2.pt sam2.yaml last.pt run.json metrics.jsonl eval.json eval.md loss_curves.png contact_sheet.png; do
  test -s "$work/run/$f"
done
grep -q "| pretrained | snow |" "$work/run/eval.md"
# Debian's python3 has torch (python3-torch); a python3 earlier on PATH may not.
python=/usr/bin/python3
[[ -x $python ]] || python=python3
"$python" - "$work/run" <<'PY'
import json, sys
run = sys.argv[1]
e = json.load(open(f"{run}/eval.json"))
for model in ("untrained", "pretrained"):
    rows = {r["biome"]: r for r in e[model]}
    assert set(rows) == {"forest", "dry_grassland", "snow", "park", "all"}, rows.keys()
    for r in rows.values():
        for k in ("point", "point_oracle", "box", "point_plus_2_corrections"):
            assert 0 <= r[k] <= 100, (model, r)
        assert r["point_oracle"] >= r["point"] - 1e-9, r
lines = [json.loads(l) for l in open(f"{run}/metrics.jsonl")]
assert [l["step"] for l in lines] == list(range(1, 7)), lines
try:
    import torch
except ImportError:
    sys.exit(0)
sd = torch.load(f"{run}/sam2.pt")["model"]
assert "image_encoder.trunk.pos_embed" in sd and "sam_mask_decoder.iou_prediction_head.layers.2.weight" in sd
for k in ("memory_attention.layers.3.linear2.weight", "memory_encoder.out_proj.weight", "maskmem_tpos_enc",
          "no_obj_embed_spatial", "obj_ptr_tpos_proj.weight"):
    assert k in sd, k
assert sd["memory_attention.layers.0.self_attn.q_proj.weight"].shape == (32, 32)
assert sd["memory_encoder.mask_downsampler.encoder.12.weight"].shape == (32, 256, 1, 1)
PY

# The checkpoint and its config load strictly into `vita sam2 predict` (on a scene of vita synth).
"$vita" synth --out "$work/scene" --scenes 1 --size 64 --seed 9 --split-fractions 1,0,0 --cross-domain none \
  --contact-sheet 0 > /dev/null
"$vita" sam2 predict --checkpoint "$work/run/sam2.pt" --config "$work/run/sam2.yaml" --image "$(ls "$work"/scene/train/images/*.png | head -1)" \
  --point 30,30 --out "$work/predict" > "$work/predict.log"
test -s "$work/predict/mask_2.png"
# ... and initialise a ViTA model of the same trunk and width.
cat > "$work/vita.yaml" <<'YAML'
image_size: 64
trunk: {embed_dim: 16, num_heads: 1, stages: [1, 1, 2, 1], global_att_blocks: [3], window_spec: [8, 4, 14, 7], pos_embed_size: [7, 7]}
hidden_dim: 32
cmt: {depth: 2, num_heads: 8, mlp_dim: 2048}
aux_depth_channels: 8
YAML
"$vita" model init --config a5-vita-cpu --config "$work/vita.yaml" --init "$work/run/sam2.pt" --out "$work/a5.pt" \
  | tee "$work/init.log"
grep -Eq "initialised from .*: [0-9]+ SAM2 tensors used" "$work/init.log"

# Same seed, same bytes.
pretrain --out "$work/again" > /dev/null
cmp "$work/run/sam2.pt" "$work/again/sam2.pt"

# Ctrl-C: a checkpoint at the step boundary, exit status 130, and --resume ends with the same weights
# (runs of 60 steps, long enough to be interrupted).
steps=60
evals=0
pretrain --out "$work/straight" > /dev/null
(exec_pretrain=1; pretrain --out "$work/interrupted") > "$work/interrupted.log" &
interrupt_when '"step":2' "$work/interrupted/metrics.jsonl" $! "$work/interrupted.log"
"$vita" sam2 pretrain --out "$work/interrupted" --resume --threads 1 > /dev/null
grep -q "interrupted at step [1-9]" "$work/interrupted.log"
cmp "$work/straight/sam2.pt" "$work/interrupted/sam2.pt"
steps=6
evals=1

# OpenBLAS threads: one by default (the run above had no OPENBLAS_NUM_THREADS), the user's choice otherwise.
if ! grep -q "threads: LibTorch 1 (intra-op), no OpenBLAS" "$work/run.log"; then
  grep -q "threads: LibTorch 1 (intra-op), OpenBLAS 1$" "$work/run.log"
  steps=2
  evals=0
  OPENBLAS_NUM_THREADS=2 pretrain --out "$work/blas2" > "$work/blas2.log"
  grep -q "threads: LibTorch 1 (intra-op), OpenBLAS 2$" "$work/blas2.log"
  steps=6
  evals=1
fi

# A finished run is not overwritten.
set +e
pretrain --out "$work/run" > /dev/null 2> "$work/refused.err"
rc=$?
set -e
test "$rc" -ne 0
grep -q "already holds a run" "$work/refused.err"
echo "sam2_pretrain.sh: all checks passed"
