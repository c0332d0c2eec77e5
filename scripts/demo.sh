#!/usr/bin/env bash
# The main job on built-in data (a fresh Debian 12 machine): the paper's ablation (Table III) in the
# paper's regime, on the synthetic off-road world. Installs what is missing, builds `vita` in Release, then
#   0. the foundation: `vita sam2 pretrain` trains the small SAM2 of examples/ablations/sam2-micro.yaml
#      with SAM's promptable-segmentation objective on the world's segments (every biome, no
#      traversability label) and writes it in the official format; cached under build/foundation/<key>/,
#      the key being the hash of its configuration, its options and the vita build, so a rerun reuses it;
#   1. per seed: `vita synth` renders a dataset (train split labelled by ambiguous simulated annotators,
#      val, an in-domain test split and the held-out biomes snow and park) with a simulated depth teacher;
#   2. `vita train` fine-tunes A1-A5 (the -cpu presets at the scale of examples/ablations/synthetic-cpu.yaml)
#      from the foundation (--init), as the paper's variants start from SAM2; the geometric variants
#      compute their pseudo-labels once;
#   3. `vita eval` on the paper's kinds of test domain: the in-domain test split, the same split under the
#      15 x 5 corruption suite (test-C, severities pooled) and the held-out biomes;
#   4. Fig. 4 (first seed only): A2 trained again with WTA and with aMCL instead of PDT; `vita diversity`
#      draws the three models' token and variance maps and prints the variance near label boundaries;
#   5. scripts/ablation_stats.py prints Table III (mean over the test domains; mean +- sd over seeds) and,
#      for each claim of the paper's Sec. IV-D, the paired difference over seeds with a 95 % interval.
# The world's settings below (annotator bias, test domains) were fixed from A1 alone before A2-A5 were
# run (docs/ablations.md, "The benchmark's regime"); they are not to be tuned on the other variants.
# Output: build/demo-ablation/ (seed-<s>/{data,runs/<variant>/{best.pt,metrics.jsonl,loss_curves.png,eval/}},
# runs-fig4/{wta,amcl}/, diversity/, table.md). Environment: VITA_DEMO_SEEDS (default 1: seed 1; N: seeds
# 1 ... N), VITA_DEMO_SCENES (default 200), VITA_DEMO_EPOCHS (default 10), VITA_JOBS.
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
seeds=${VITA_DEMO_SEEDS:-1}
rm -rf "$out"
mkdir -p "$out"
export OPENBLAS_NUM_THREADS=1
started=$SECONDS

# 0. The foundation checkpoint, made once per configuration and build.
foundation_args=(--config "$root/examples/ablations/sam2-micro.yaml" --steps 400 --warmup 20 --batch-size 4
                 --masks-per-image 8 --corrections 2 --mask-only 1 --iou-loss kl --eval-scenes 6 --seed 0 --threads "$(nproc)")
key=$({ cat "$root/examples/ablations/sam2-micro.yaml"; echo "${foundation_args[*]}"; cat "$vita";
        cat "$root"/build/release/lib/vita/vita-torch-commands.so; } | sha256sum | cut -c1-16)
foundation="$root/build/foundation/$key"
if [[ -s "$foundation/sam2.pt" ]]; then
  echo "=== demo: foundation $foundation (cached)"
else
  echo "=== demo: foundation: vita sam2 pretrain (cached afterwards in $foundation)"
  rm -rf "$foundation.partial"
  "$vita" sam2 pretrain "${foundation_args[@]}" --out "$foundation.partial"
  mv "$foundation.partial" "$foundation"
fi
cp "$foundation/eval.md" "$out/foundation-eval.md"
pretrained=$((SECONDS - started))

seed_dirs=()
for seed in $(seq 1 "$seeds"); do
  dir="$out/seed-$seed"
  mkdir -p "$dir/runs"
  printf 'train: {seed: %d}\n' "$seed" > "$dir/seed.yaml"
  # The world of the benchmark: the annotators' labels shifted outwards by 4 % of the width on
  # average (fixed from A1, docs/ablations.md).
  "$vita" synth --out "$dir/data" --scenes "${VITA_DEMO_SCENES:-200}" --size 128 --seed "$seed" \
    --split-fractions 0.6,0.1,0.1,0.2 --annotator-bias 0.04 --contact-sheet 6
  for variant in a1-genie a2-su a3-gd a4-su-gd a5-vita; do
    echo "=== demo: seed $seed, $variant"
    "$vita" train --config "$variant-cpu" --config "$root/examples/ablations/synthetic-cpu.yaml" --config "$dir/seed.yaml" \
      --init "$foundation/sam2.pt" --data "$dir/data" --out "$dir/runs/$variant" --epochs "${VITA_DEMO_EPOCHS:-10}" \
      --threads "$(nproc)" --workers 1
    "$vita" eval --model "$dir/runs/$variant/best.pt" --out "$dir/runs/$variant/eval" \
      --dataset "synth:$dir/data,split=test,name=test,corrupt=yes" --dataset "synth:$dir/data,split=test-snow,name=test-snow" \
      --dataset "synth:$dir/data,split=test-park,name=test-park" --corruptions all \
      --threads "$(nproc)" --workers 1 --panels 2
  done
  seed_dirs+=("$dir/runs")
done

# Fig. 4: the same three-token model (A2) trained with WTA and with aMCL instead of PDT, same data,
# seed and foundation, against PDT's A2: token maps, variance maps, and the variance near label boundaries.
first="$out/seed-1"
for strategy in wta amcl; do
  echo "=== demo: fig4-$strategy (A2 with $strategy instead of PDT)"
  "$vita" train --config a2-su-cpu --config "$root/examples/ablations/synthetic-cpu.yaml" --config "$first/seed.yaml" \
    --config "$root/examples/ablations/diversity-$strategy.yaml" --init "$foundation/sam2.pt" \
    --data "$first/data" --out "$out/runs-fig4/$strategy" --epochs "${VITA_DEMO_EPOCHS:-10}" --threads "$(nproc)" --workers 1
done
"$vita" diversity --model PDT="$first/runs/a2-su/best.pt" --model WTA="$out/runs-fig4/wta/best.pt" \
  --model aMCL="$out/runs-fig4/amcl/best.pt" --data "$first/data" --split test --out "$out/diversity" \
  --threads "$(nproc)" --workers 1
python3 "$root/scripts/ablation_stats.py" "${seed_dirs[@]}" | tee "$out/table.md"
echo "demo: the ablation on the synthetic world took $((SECONDS - started)) s after the build ($pretrained s of them for the foundation); results in $out"
