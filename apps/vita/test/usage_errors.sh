#!/usr/bin/env bash
# Usage errors of the vita program: each exits with status 2 and writes exactly one line to
# stderr, "vita: error: <what> (see '<command> --help')"; --help and --version exit 0.
#   usage_errors.sh <vita> <work folder> <with sam2: 0|1> <with yaml: 0|1>
set -u
vita=$1 work=$2 with_sam2=$3 with_yaml=$4
rm -rf "$work" && mkdir -p "$work" || exit 1
failures=0

# expect <status> <text the one stderr line must contain> -- <command ...>
expect() {
    local status=$1 text=$2
    shift 3
    local err rc
    err=$("$@" 2>&1 >/dev/null)
    rc=$?
    if [ "$rc" -ne "$status" ]; then
        echo "FAIL: status $rc, expected $status: $*"; echo "  stderr: $err"; failures=$((failures + 1)); return
    fi
    if [ "$status" -eq 2 ] && [ "$(printf '%s\n' "$err" | wc -l)" -ne 1 ]; then
        echo "FAIL: stderr is not one line: $*"; echo "  stderr: $err"; failures=$((failures + 1)); return
    fi
    case "$err" in
        *"$text"*) echo "ok ($rc): $err" ;;
        *) echo "FAIL: stderr lacks '$text': $*"; echo "  stderr: $err"; failures=$((failures + 1)) ;;
    esac
}

expect 0 "" -- "$vita" --version
expect 2 "vita: error: A subcommand is required (see 'vita --help')" -- "$vita"
expect 2 "vita: error: A subcommand is required (see 'vita --help')" -- "$vita" frobnicate
expect 0 "" -- "$vita" synth --help
expect 2 "vita: error: --out is required (see 'vita synth --help')" -- "$vita" synth --scenes 2
expect 2 "vita: error: The following argument was not expected: --bogus (see 'vita synth --help')" \
    -- "$vita" synth --out "$work/s" --bogus
expect 2 "vita: error: Could not convert: --scenes = many (see 'vita synth --help')" \
    -- "$vita" synth --out "$work/s" --scenes many
expect 2 "vita: error: --depth is required (see 'vita pseudo-labels --help')" -- "$vita" pseudo-labels
# invalid option values of pseudo-labels are usage errors, found before any image is read
pl=("$vita" pseudo-labels --depth "$work" --labels "$work" --out "$work/pl" --depth-kind depth)
expect 2 "--depth-kind: disparity not in {depth,inverse_depth} (see 'vita pseudo-labels --help')" \
    -- "$vita" pseudo-labels --depth "$work" --labels "$work" --out "$work/pl" --depth-kind disparity
expect 2 "--occlusion: sideways not in {one-sided,keep,invalid}" -- "${pl[@]}" --occlusion sideways
expect 2 "--on-error: ignore not in {stop,skip}" -- "${pl[@]}" --on-error ignore
expect 2 "--shard: must read i/n (e.g. 0/4), got '1-4' (see 'vita pseudo-labels --help')" -- "${pl[@]}" --shard 1-4
expect 2 "--shard: i/n needs 0 <= i < n, got '4/4'" -- "${pl[@]}" --shard 4/4
expect 2 "--fallback-prior: height and width must lie in (0, 1], got 1.500000" -- "${pl[@]}" --fallback-prior 0.25,1.5
expect 2 "--intrinsics: fx and fy must be > 0 and all four finite" -- "${pl[@]}" --intrinsics 0,100,32,24
expect 2 "--intrinsics: At least 4 required but received 3" -- "${pl[@]}" --intrinsics 1,2,3
expect 2 "vita: error: --depth-quantum: '-1' is neither 'auto' nor a number >= 0 (see 'vita pseudo-labels --help')" \
    -- "${pl[@]}" --depth-quantum -1
# Every numeric option of every command refuses a value out of its bounds with status 2 and one
# line under 120 characters that names the option, the bound and the value as typed:
#   vita: error: --epochs: must be > 0, got -3 (see 'vita train --help')
# bounded <option> <bad value> <bound> -- <command with its required options>
bounded() {
    local option=$1 value=$2 bound=$3
    shift 4
    local line
    line=$("$@" "$option" "$value" 2>&1 >/dev/null | head -1)
    if [ "${#line}" -ge 120 ]; then
        echo "FAIL: ${#line} characters, expected < 120: $* $option $value"; echo "  stderr: $line"
        failures=$((failures + 1))
    fi
    expect 2 "vita: error: $option: must be $bound, got $value (see '" -- "$@" "$option" "$value"
}
synth=("$vita" synth --out "$work/s")
bounded --scenes 0 "> 0" -- "${synth[@]}"
bounded --size -5 "> 0" -- "${synth[@]}"
bounded --split-fractions -0.1 ">= 0" -- "${synth[@]}"
bounded --hfov 180 "in (0, 180)" -- "${synth[@]}"
bounded --fog-probability 1.5 "in [0, 1]" -- "${synth[@]}"
bounded --low-light-probability -1 "in [0, 1]" -- "${synth[@]}"
bounded --object-density -1 ">= 0" -- "${synth[@]}"
bounded --teacher-distortion 1 "in [0, 1)" -- "${synth[@]}"
bounded --teacher-noise -1 ">= 0" -- "${synth[@]}"
bounded --teacher-blur -0.5 ">= 0" -- "${synth[@]}"
bounded --teacher-missing 1 "in [0, 1)" -- "${synth[@]}"
bounded --max-slope 0 "in (0, 90]" -- "${synth[@]}"
bounded --max-elevation 0 "> 0" -- "${synth[@]}"
bounded --contact-sheet -1 ">= 0" -- "${synth[@]}"
bounded --threads -1 ">= 0" -- "${synth[@]}"
bounded --threads nan ">= 0" -- "${synth[@]}"
bounded --size inf "> 0" -- "${synth[@]}"
bounded --depth-scale 0 "> 0" -- "${pl[@]}"
bounded --irls-iterations 0 "in [1, 1000]" -- "${pl[@]}"
bounded --edge-ratio 0.5 "> 1" -- "${pl[@]}"
bounded --jump-quanta -1 ">= 0" -- "${pl[@]}"
bounded --beta -1 "> 0" -- "${pl[@]}"
bounded --threads -2 ">= 0" -- "${pl[@]}"
bounded --threads -1 ">= 0" -- "$vita" corrupt --in "$work" --out "$work/c"
bounded --depth-scale 0 "> 0" -- "$vita" data check --dataset folder --root "$work"
bounded --threads -1 ">= 0" -- "$vita" data check --dataset folder --root "$work"
if [ "$with_sam2" = 1 ]; then
    printf 'not a model' > "$work/model.pt"
    train=("$vita" train --data "$work" --out "$work/t")
    bounded --epochs -3 "> 0" -- "${train[@]}"
    bounded --max-steps -1 ">= 0" -- "${train[@]}"
    bounded --batch-size 0 "> 0" -- "${train[@]}"
    bounded --threads -1 ">= 0" -- "${train[@]}"
    bounded --workers 0 "> 0" -- "${train[@]}"
    bounded --nproc-per-node 0 "in [1, 256]" -- "${train[@]}"
    bounded --dist-timeout 0 "> 0" -- "${train[@]}"
    eval=("$vita" eval --model "$work/model.pt" --data "$work")
    bounded --panels -1 ">= 0" -- "${eval[@]}"
    bounded --batch 0 "> 0" -- "${eval[@]}"
    bounded --threads -1 ">= 0" -- "${eval[@]}"
    bounded --workers 0 "> 0" -- "${eval[@]}"
    infer=("$vita" infer --model "$work/model.pt" --images "$work" --out "$work/i")
    bounded --batch 0 "> 0" -- "${infer[@]}"
    bounded --threads -1 ">= 0" -- "${infer[@]}"
    diversity=("$vita" diversity --model "a=$work/model.pt" --model "b=$work/model.pt" --data "$work")
    bounded --images -1 ">= 0" -- "${diversity[@]}"
    bounded --band -1 ">= 0" -- "${diversity[@]}"
    bounded --batch 0 "> 0" -- "${diversity[@]}"
    bounded --threads -1 ">= 0" -- "${diversity[@]}"
    bounded --workers 0 "> 0" -- "${diversity[@]}"
    bounded --image-size 0 "> 0" -- "$vita" model info --config a5-vita
    sam2=("$vita" sam2 encode --checkpoint "$work/model.pt" --image "$work/model.pt" --out "$work/o")
    bounded --size 0 "> 0" -- "${sam2[@]}"
    bounded --threads -1 ">= 0" -- "${sam2[@]}"
    pretrain=("$vita" sam2 pretrain --out "$work/p" --config tiny)
    for o in --size --steps --batch-size --masks-per-image --log-every; do bounded "$o" 0 "> 0" -- "${pretrain[@]}"; done
    for o in --corrections --mask-only --loss-size --lr-encoder --lr-decoder --weight-decay --grad-clip --warmup \
             --eval-scenes --checkpoint-every --threads; do
        bounded "$o" -1 ">= 0" -- "${pretrain[@]}"
    done
    bounded --box-probability 1.5 "in [0, 1]" -- "${pretrain[@]}"
    bounded --final-lr-ratio -0.5 "in [0, 1]" -- "${pretrain[@]}"
    expect 2 "--mask-only: must be 0 with --feed-back-mask false" -- "${pretrain[@]}" --feed-back-mask false
    expect 2 "--iou-loss: 'huber' is none of l1 (SAM2), mse (SAM), kl" -- "${pretrain[@]}" --iou-loss huber
fi
expect 2 "vita: error: A subcommand is required (see 'vita data --help')" -- "$vita" data
expect 2 "vita: error: --dataset is required (see 'vita data check --help')" -- "$vita" data check --root "$work"
expect 1 "does not exist" -- "$vita" data check --dataset cityscapes --root "$work" --split val

if [ "$with_sam2" = 1 ]; then
    # a 4x3 grey image (OpenCV reads PGM) and a file that stands for the checkpoint: every check
    # below happens before the checkpoint is read
    printf 'P2\n4 3\n255\n0 10 20 30\n40 50 60 70\n80 90 100 110\n' > "$work/image.pgm"
    printf 'not a checkpoint' > "$work/model.pt"
    common=(--checkpoint "$work/model.pt" --image "$work/image.pgm" --out "$work/o")
    expect 2 "vita: error: --point: '10,1' lies outside the 4x3 image '$work/image.pgm'; expected 0 <= x <= 4 and 0 <= y <= 3 (see 'vita sam2 predict --help')" \
        -- "$vita" sam2 predict "${common[@]}" --point 10,1
    expect 2 "--point: '1,-0.5' lies outside" -- "$vita" sam2 predict "${common[@]}" --point 2,2 --point 1,-0.5
    expect 2 "--point: '1,1,2': the label must be 1 (object) or 0 (background)" \
        -- "$vita" sam2 predict "${common[@]}" --point 1,1,2
    expect 2 "--point: '1,x' has the non-number 'x'" -- "$vita" sam2 predict "${common[@]}" --point 1,x
    expect 2 "--box: '0,0,1' has 3 numbers, expected 4" -- "$vita" sam2 predict "${common[@]}" --box 0,0,1
    expect 2 "--point or --box is required (see 'vita sam2 predict --help')" -- "$vita" sam2 predict "${common[@]}"
    expect 2 "--config: 'huge' is neither a model size" -- "$vita" sam2 encode "${common[@]}" --config huge
    # a point on the image and a valid config pass the checks: the stand-in checkpoint then fails
    # to load, a failure on the input (status 1), not a usage error
    expect 1 "'$work/model.pt' is not a checkpoint" -- "$vita" sam2 predict "${common[@]}" --point 4,3 --config tiny
    if [ "$with_yaml" = 1 ]; then
        cat > "$work/small.yaml" <<'YAML'
model:
  _target_: sam2.modeling.sam2_base.SAM2Base
  image_encoder:
    _target_: sam2.modeling.backbones.image_encoder.ImageEncoder
    scalp: 1
    trunk:
      _target_: sam2.modeling.backbones.hieradet.Hiera
      embed_dim: 96
      num_heads: 1
    neck:
      _target_: sam2.modeling.backbones.image_encoder.FpnNeck
      position_encoding:
        _target_: sam2.modeling.position_encoding.PositionEmbeddingSine
        num_pos_feats: 256
      d_model: 256
      backbone_channel_list: [768, 384, 192, 96]
  image_size: 1024
  use_high_res_features_in_sam: true
  directly_add_no_mem_embed: true
YAML
        expect 2 "vita: error: --size: 512 contradicts image_size 1024 of SAM2 config '$work/small.yaml'; leave --size out or give 1024 (see 'vita sam2 encode --help')" \
            -- "$vita" sam2 encode "${common[@]}" --config "$work/small.yaml" --size 512
        expect 1 "'$work/model.pt' is not a checkpoint" -- "$vita" sam2 encode "${common[@]}" --config "$work/small.yaml" --size 1024
        expect 1 "'$work/model.pt' is not a checkpoint" -- "$vita" sam2 encode "${common[@]}" --config "$work/small.yaml"
        # Inputs of the fuzzing campaign (docs/fuzzing.md, "Findings"): a SAM2 config that is a YAML
        # scalar threw YAML::BadSubscript; a key that is a YAML list threw
        # YAML::TypedBadConversion, and aliases of aliases expanded 2^24 values out of 600 bytes.
        printf 'model\n' > "$work/scalar.yaml"
        expect 1 "vita: SAM2 config '$work/scalar.yaml' is not a YAML map (it needs a 'model' mapping)" \
            -- "$vita" sam2 encode "${common[@]}" --config "$work/scalar.yaml"
        printf '? [a, b]\n: 1\n' > "$work/key.yaml"
        expect 1 "vita: config '$work/key.yaml': a key is a YAML list, not a name" \
            -- "$vita" model info --config "$work/key.yaml"
        printf 'a0: &a0 [1, 1]\n' > "$work/bomb.yaml"
        for i in $(seq 1 23); do printf 'a%d: &a%d [*a%d, *a%d]\n' "$i" "$i" $((i - 1)) $((i - 1)) >> "$work/bomb.yaml"; done
        expect 1 "vita: config '$work/bomb.yaml' holds more than 100000 values once its YAML aliases are expanded" \
            -- timeout 120 "$vita" model info --config "$work/bomb.yaml"
    fi
fi

[ "$failures" -eq 0 ] || { echo "$failures usage-error checks failed"; exit 1; }
echo "every usage-error check passed"
