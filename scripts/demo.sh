#!/usr/bin/env bash
# The main job on built-in data (a fresh Debian 12 machine): the paper's ablation (Table III) on the
# synthetic off-road world. Installs what is missing, builds the `vita` program in Release, then
#   1. `vita synth` renders a dataset (train split labelled by ambiguous simulated annotators, val,
#      an in-domain test split and the cross-domain biomes snow and park) with a simulated depth
#      teacher;
#   2. `vita train` trains A1-A5 (the -cpu presets at the scale of examples/ablations/synthetic-cpu.yaml)
#      from random initialisation; the geometric variants compute their pseudo-labels once;
#   3. `vita eval` evaluates each on the test splits against the geometry-aware evaluation labels;
#   4. Fig. 4: A2 trained again with WTA and with aMCL instead of PDT; `vita diversity` draws the
#      three models' token and variance maps and prints the variance near label boundaries;
#   5. scripts/ablation_table.py prints Table III (mean over the test domains) and the per-domain table.
# Output: build/demo-ablation/ (data/, runs/<variant>/{best.pt,metrics.jsonl,loss_curves.png,eval/},
# runs-fig4/{wta,amcl}/, diversity/, table.md). Environment: VITA_DEMO_SCENES (default 200), VITA_DEMO_EPOCHS (default 10),
# VITA_DEMO_SEED (default 3), VITA_JOBS. The geometry-only demo of earlier versions is
# `vita synth --out DIR --evaluate`.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/scripts/setup-debian.sh"
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$root" CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime"
fi
cmake -S "$root" -B "$root/build/release" -G Ninja "${launcher[@]}" -DCMAKE_BUILD_TYPE=Release
cmake --build "$root/build/release" -j "${VITA_JOBS:-$(nproc)}" --target vita_cli
vita="$root/build/release/bin/vita"
if ! "$vita" train --help >/dev/null 2>&1; then
  echo "demo: this vita was built without LibTorch (libtorch-dev); the ablation needs it" >&2
  exit 1
fi
out="$root/build/demo-ablation"
seed=${VITA_DEMO_SEED:-3}
rm -rf "$out"
mkdir -p "$out/runs"
export OPENBLAS_NUM_THREADS=1
started=$SECONDS
"$vita" synth --out "$out/data" --scenes "${VITA_DEMO_SCENES:-200}" --size 128 --seed "$seed" \
  --split-fractions 0.6,0.1,0.1,0.2 --contact-sheet 6
for variant in a1-genie a2-su a3-gd a4-su-gd a5-vita; do
  echo "=== demo: $variant"
  "$vita" train --config "$variant-cpu" --config "$root/examples/ablations/synthetic-cpu.yaml" \
    --data "$out/data" --out "$out/runs/$variant" --epochs "${VITA_DEMO_EPOCHS:-10}" --threads "$(nproc)" --workers 1
  "$vita" eval --model "$out/runs/$variant/best.pt" --data "$out/data" --out "$out/runs/$variant/eval" \
    --threads "$(nproc)" --workers 1 --panels 2
done
# Fig. 4: the same three-token model (A2) trained with WTA and with aMCL instead of PDT, same data
# and seed, against PDT's A2: token maps, variance maps, and the variance near label boundaries.
for strategy in wta amcl; do
  echo "=== demo: fig4-$strategy (A2 with $strategy instead of PDT)"
  "$vita" train --config a2-su-cpu --config "$root/examples/ablations/synthetic-cpu.yaml" \
    --config "$root/examples/ablations/diversity-$strategy.yaml" \
    --data "$out/data" --out "$out/runs-fig4/$strategy" --epochs "${VITA_DEMO_EPOCHS:-10}" --threads "$(nproc)" --workers 1
done
"$vita" diversity --model PDT="$out/runs/a2-su/best.pt" --model WTA="$out/runs-fig4/wta/best.pt" \
  --model aMCL="$out/runs-fig4/amcl/best.pt" --data "$out/data" --split test --out "$out/diversity" \
  --threads "$(nproc)" --workers 1
python3 "$root/scripts/ablation_table.py" "$out/runs" | tee "$out/table.md"
echo "demo: the ablation on the synthetic world took $((SECONDS - started)) s after the build; results in $out"
