#!/usr/bin/env bash
# `vita sam2 encode` and `vita sam2 predict` end to end on a small SAM2 checkpoint that
# python3-torch saves here (sam2_fixture.py: the golden model of tests/data/sam2, official key
# names, two video-only tensors for the loader to skip) with its official-style YAML config and a
# 128 x 128 PNG; then vita_torch_tests' hidden case [sam2_cli] recomputes every output with the
# library from the same checkpoint (the image normalised by hand) and compares: the .npy features,
# the low-resolution logits, the mask PNGs and the scores. Exit 77 (skipped) without
# /usr/bin/python3 and torch (scripts/setup-debian.sh installs python3-torch).
#   sam2_cli.sh <vita> <vita_torch_tests> <work folder> <tests/data/sam2>
set -euo pipefail
vita=$1 tests=$2 work=$3 golden=$4
[ -x /usr/bin/python3 ] || exit 77
rm -rf "$work" && mkdir -p "$work"
/usr/bin/python3 "$(dirname "$0")/sam2_fixture.py" "$work" "$golden" || exit $?  # 77: no torch, skipped
common=(--checkpoint "$work/sam2_tiny.pt" --config "$work/sam2_tiny.yaml" --image "$work/image.png" --threads 1)
"$vita" sam2 encode "${common[@]}" --out "$work/encode"
"$vita" sam2 predict "${common[@]}" --point 40,70 --out "$work/predict"
"$vita" sam2 predict "${common[@]}" --point 40,70 --point 100,20,0 --single-mask --out "$work/predict_single"
VITA_SAM2_CLI_DIR=$work "$tests" "[sam2_cli]"
