#!/usr/bin/env bash
# Builds the benchmarks of bench/ and runs them, then prints the tables of docs/performance.md
# from this run's JSON results (medians of repetitions; every ratio is between rows of one run).
#
#   scripts/bench.sh [--build DIR] [--out DIR] [--reps N] [SECTION ...]
#
# SECTION: geometry labeller postprocess losses synth corrupt sam2 vita training distributed
# (default: all).
# N (default 5) is the number of repetitions of every Google Benchmark row (the table gives their
# median) and of rounds of the distributed runs. A repetition of `training` takes 3 steps of each of
# 4 models (about 1.5 min on the 2-vCPU VM), of `sam2` 12 encoder passes, of `vita` 6 forwards.
# DIR defaults to build/release (configured Release with LibTorch if it does not exist yet), the
# results go to OUT (default: DIR/bench-results) as SECTION[-avx2].json, the machine and load
# averages in machine.txt (appended to by each run) and the tables in summary.md.
#
# geometry and postprocess run twice on a CPU with AVX-512: at the best instruction set, and with
# every library capped at AVX2 on the same machine (VITA_ISA for vita's loops, ATEN_CPU_CAPABILITY
# and DNNL_MAX_CPU_ISA for LibTorch, NPY_DISABLE_CPU_FEATURES and OPENBLAS_CORETYPE for NumPy).
# A capped run is not another machine: the caches, memory and clock stay those of this one.
# Both sides of a comparison run on one thread: OPENBLAS_NUM_THREADS=1 (and OMP/MKL) for NumPy and
# OpenBLAS, at::set_num_threads(1) inside the LibTorch benchmarks.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build/release out="" reps=5
sections=()
while [ $# -gt 0 ]; do
    case $1 in
        --build) build=$2; shift 2 ;;
        --out) out=$2; shift 2 ;;
        --reps) reps=$2; shift 2 ;;
        -h|--help) sed -n '2,/^[^#]/{/^#/p}' "$0"; exit 0 ;;
        *) sections+=("$1"); shift ;;
    esac
done
[ ${#sections[@]} -gt 0 ] || sections=(geometry labeller postprocess losses synth corrupt sam2 vita training distributed)
out=${out:-$build/bench-results}
mkdir -p "$out"

if [ ! -f "$build/build.ninja" ]; then
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DVITA_WITH_TORCH=AUTO
fi
targets=()
for s in "${sections[@]}"; do
    case $s in
        geometry|postprocess|losses|synth|corrupt) targets+=("bench_$s") ;;
        sam2|vita|training) targets+=("bench_torch_$s") ;;
        labeller) targets+=(vita_cli) ;;
        distributed) targets+=(dist_worker) ;;
        *) echo "bench.sh: unknown section '$s'" >&2; exit 2 ;;
    esac
done
cmake --build "$build" --target "${targets[@]}" -- -j"${VITA_BENCH_JOBS:-2}"

export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1
has_avx512=0
grep -q ' avx512f ' /proc/cpuinfo && grep -q ' avx512bw ' /proc/cpuinfo && has_avx512=1
avx2_cap=(VITA_ISA=avx2 ATEN_CPU_CAPABILITY=avx2 DNNL_MAX_CPU_ISA=AVX2 OPENBLAS_CORETYPE=Haswell
          "NPY_DISABLE_CPU_FEATURES=AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL")
{
    echo "run of $(date -u '+%Y-%m-%d %H:%M UTC'): ${sections[*]}"
    echo "cpu: $(lscpu | sed -n 's/^Model name: *//p') (family $(lscpu | sed -n 's/^CPU family: *//p'), model $(lscpu | sed -n 's/^Model: *//p')), $(getconf _NPROCESSORS_ONLN) CPUs, AVX-512 F+BW: $([ $has_avx512 = 1 ] && echo yes || echo no)"
    echo "compiler: $(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$build/CMakeCache.txt") $(${CXX:-c++} -dumpfullversion 2>/dev/null || true)"
} | tee -a "$out/machine.txt"

gbench() {  # gbench NAME COMMAND...: runs a benchmark program with its JSON results in OUT/NAME.json
    local name=$1; shift
    echo "== $name: $*"
    "$@" --benchmark_out="$out/$name.json" --benchmark_out_format=json --benchmark_color=false
}
agg=(--benchmark_repetitions="$reps" --benchmark_report_aggregates_only=true)
for s in "${sections[@]}"; do
    echo "load average before $s: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/machine.txt"
    case $s in
        geometry)
            gbench geometry "$build/bench/bench_geometry" "${agg[@]}"
            if [ $has_avx512 = 1 ]; then
                gbench geometry-avx2 env "${avx2_cap[@]}" "$build/bench/bench_geometry" "${agg[@]}"
            fi
            ;;
        postprocess)
            gbench postprocess "$build/bench/bench_postprocess" "${agg[@]}" --benchmark_min_time=0.5
            if [ $has_avx512 = 1 ]; then
                gbench postprocess-avx2 env "${avx2_cap[@]}" "$build/bench/bench_postprocess" "${agg[@]}" \
                    --benchmark_min_time=0.5
                # LibTorch 1.13 runs its AVX2 kernels on an AVX-512 CPU unless told: its best, too
                gbench postprocess-torch-avx512 env ATEN_CPU_CAPABILITY=avx512 "$build/bench/bench_postprocess" \
                    "${agg[@]}" --benchmark_min_time=0.5 --benchmark_filter='torch_eager|fused/host_reused_buffers$|floor'
            fi
            ;;
        labeller)  # `vita pseudo-labels` over 256 analytic 512 x 512 scenes, 1 and 2 worker threads
            /usr/bin/python3 "$root/bench/bench_geometry.py" make-folder "$out/pl512" 256 512
            : > "$out/labeller.txt"
            for t in 1 2; do
                /usr/bin/time -o "$out/time.txt" -f "threads $t: wall %e s, user %U s, sys %S s, cpu %P" \
                    "$build/bin/vita" pseudo-labels --depth "$out/pl512/depth" --labels "$out/pl512/labels" \
                    --out "$out/pl512/out" --depth-kind depth --overwrite --threads $t | tee -a "$out/labeller.txt"
                cat "$out/time.txt" >> "$out/labeller.txt"
            done
            rm -rf "$out/pl512" "$out/time.txt"
            ;;
        losses) gbench losses "$build/bench/bench_losses" "${agg[@]}" --benchmark_min_time=1 ;;
        synth) gbench synth "$build/bench/bench_synth" "${agg[@]}" --benchmark_min_time=1 ;;
        corrupt)
            gbench corrupt "$build/bench/bench_corrupt" "${agg[@]}" --benchmark_min_time=0.5
            if [ $has_avx512 = 1 ]; then  # the corruptions with isa::run kernels (and NumPy) capped at AVX2
                gbench corrupt-avx2 env "${avx2_cap[@]}" "$build/bench/bench_corrupt" "${agg[@]}" \
                    --benchmark_min_time=0.5 --benchmark_filter='gaussian_noise|snow|fog|baseline'
            fi
            ;;
        # the model rows time a fixed number of iterations each (bench/bench_torch_*.cpp); N repetitions
        # of them, in random order for vita so that no row alone pays the first run's page faults
        sam2) gbench sam2 "$build/bench/bench_torch_sam2" "${agg[@]}" --benchmark_filter='threads:1' ;;
        vita) gbench vita "$build/bench/bench_torch_vita" "${agg[@]}" --benchmark_enable_random_interleaving=true ;;
        training) gbench training "$build/bench/bench_torch_training" "${agg[@]}" ;;
        distributed) bash "$root/bench/distributed_scaling.sh" "$build" "$reps" | tee "$out/distributed.txt" ;;
    esac
done
echo "load average after the last: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/machine.txt"
/usr/bin/python3 "$root/bench/summary.py" "$out" | tee "$out/summary.md"
