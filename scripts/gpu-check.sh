#!/usr/bin/env bash
# The CUDA path of the model and its training, run and measured: builds tools/gpu_check (the
# runner, one translation unit over LibTorch and the header-only vita headers) against the
# LibTorch at hand, runs its five checks and writes under the output folder:
#   gpu-check.json  every check's status, reason and figures (tools/gpu_check/report.hpp)
#   gpu-check.md    the same as a summary, plus how it was built and on what
#   build.log, run.log
# On a device machine (PyTorch with CUDA, CMake and ninja, no package registry) it builds against
# the LibTorch inside the torch wheel (torch.utils.cmake_prefix_path; if that CMake package cannot
# be configured, from the wheel's files alone); on a CPU machine against the system's LibTorch
# (Debian's), and the CUDA checks report "skipped" with the reason. docs/performance.md ("GPU")
# gives the device tool's command.
#
# Usage: scripts/gpu-check.sh [--out DIR] [--quick] [--runner PATH] [--build-dir DIR] [--jobs N]
#                             [-- RUNNER-OPTIONS...]
#   --out DIR        output folder (default: $OUT, else ./gpu-check-out)
#   --quick          the micro model and few iterations: the CPU test's seconds-long run
#   --runner PATH    use this vita_gpu_check instead of building one (the ctest passes the one
#                    its build made)
#   --build-dir DIR  where to configure (default: build/gpu-check)
#   --jobs N         build parallelism (default: nproc)
# Exit status: the runner's (0: no check failed or threw), or 3 when the runner could not be built.
set -uo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=${OUT:-$PWD/gpu-check-out}
quick=0 runner="" build="$root/build/gpu-check" jobs=$(nproc)
runner_args=()
while (($#)); do
  case $1 in
    --out) out=$2; shift 2 ;;
    --quick) quick=1; shift ;;
    --runner) runner=$2; shift 2 ;;
    --build-dir) build=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --) shift; runner_args=("$@"); break ;;
    *) echo "gpu-check.sh: unknown option '$1' (see the header of $0)" >&2; exit 2 ;;
  esac
done
mkdir -p "$out"
out=$(cd "$out" && pwd)
notes=()  # how it was built, for the summary
note() { notes+=("$*"); echo "gpu-check: $*"; }

# --- the LibTorch to build against --------------------------------------------------------------
torch_py() { python3 -c "import torch, os; $1" 2>/dev/null; }
torch_dir=$(torch_py 'print(os.path.dirname(torch.__file__))' || true)
torch_prefix=$(torch_py 'print(torch.utils.cmake_prefix_path)' || true)
[[ -n $torch_prefix && -d $torch_prefix/Torch ]] || torch_prefix=""
[[ -n $torch_dir && -f $torch_dir/lib/libtorch.so ]] || torch_dir=""
if [[ -n $torch_dir ]]; then
  note "python3's torch: $(torch_py 'print(torch.__version__, "CUDA", torch.version.cuda, "cxx11_abi", int(torch.compiled_with_cxx11_abi()))') at $torch_dir"
fi

# The CUDA runtime's headers (peak memory), for the build from the wheel's files.
cuda_include() {
  local d
  for d in "${CUDA_HOME:-/usr/local/cuda}/include" /usr/local/cuda/include "$torch_dir"/../nvidia/cuda_runtime/include \
           "$torch_dir"/../nvidia/cu*/include; do
    [[ -f $d/cuda_runtime_api.h ]] && { echo "$d"; return; }
  done
}

build_runner() {
  local generator=() launcher=() t0=$SECONDS built=0
  command -v ninja >/dev/null && generator=(-G Ninja)
  command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  local common=(-S "$root/tools/gpu_check" "${generator[@]}" "${launcher[@]}" -DCMAKE_BUILD_TYPE=Release)
  local mode="find_package(Torch)"
  if ! cmake "${common[@]}" -B "$build" ${torch_prefix:+"-DCMAKE_PREFIX_PATH=$torch_prefix"} >>"$out/build.log" 2>&1; then
    [[ -n $torch_dir ]] || { note "configure failed and no torch wheel to build from (build.log)"; return 1; }
    note "LibTorch's CMake package did not configure (build.log); building from the wheel's files"
    build="$build-wheel" mode="the wheel's files"
    local abi inc
    abi=$(torch_py 'print(int(torch.compiled_with_cxx11_abi()))' || echo 1)
    inc=$(cuda_include || true)
    [[ -n $inc ]] || note "no cuda_runtime_api.h found: no peak memory figures"
    cmake "${common[@]}" -B "$build" "-DVITA_GPU_CHECK_TORCH_DIR=$torch_dir" "-DVITA_GPU_CHECK_CXX11_ABI=$abi" \
      "-DVITA_GPU_CHECK_CUDA_INCLUDE=$inc" >>"$out/build.log" 2>&1 || { note "configure failed (build.log)"; return 1; }
  fi
  # Optional parts, dropped one after the other if the build fails against this LibTorch: the
  # data-parallel check (c10d's headers), then the peak-memory reading (the CUDA runtime's
  # headers) and the profile (Kineto's C++ API).
  local flags=("$dp_flags" "-DVITA_GPU_CHECK_NO_DATA_PARALLEL=1"
               "-DVITA_GPU_CHECK_NO_DATA_PARALLEL=1 -DVITA_GPU_CHECK_NO_CUDA_HEADERS=1 -DVITA_GPU_CHECK_NO_PROFILER=1") f
  for f in "${flags[@]}"; do
    [[ $f == "$dp_flags" ]] || note "the build failed (build.log); again with CXXFLAGS '$f'"
    if cmake "$build" "-DCMAKE_CXX_FLAGS=$f" >>"$out/build.log" 2>&1 && cmake --build "$build" -j "$jobs" >>"$out/build.log" 2>&1; then
      built=1
      break
    fi
  done
  ((built)) || { note "no build succeeded (build.log)"; return 1; }
  runner="$build/vita_gpu_check"
  note "built $runner with $(c++ --version 2>/dev/null | head -1) against LibTorch through $mode in $((SECONDS - t0)) s, $jobs jobs"
}

# The GPUs, and with 2 or more, NCCL for the data-parallel check (USE_C10D_NCCL and nccl.h).
gpu="" gpus=0 dp_flags=""
if command -v nvidia-smi >/dev/null && gpu=$(nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader 2>/dev/null); then
  gpus=$(grep -c . <<<"$gpu")
  note "nvidia-smi: ${gpu//$'\n'/; }"
fi
if ((gpus >= 2)); then
  for d in "$torch_dir"/../nvidia/nccl/include /usr/include /usr/local/cuda/include; do
    [[ -f $d/nccl.h ]] && { dp_flags="-DUSE_C10D_NCCL -I$d"; break; }
  done
  [[ -n $dp_flags ]] || note "$gpus GPUs but no nccl.h found: the data-parallel check will say it lacks NCCL"
fi

: >"$out/build.log"
if [[ -z $runner ]]; then
  build_runner || { tail -30 "$out/build.log"; exit 3; }
fi

# --- run ------------------------------------------------------------------------------------------
args=(--out "$out")
((quick)) && args+=(--model micro --warmup 1 --iterations 2 --batches 1,2 --train-batch 2)
if ((gpus >= 1)); then
  args+=(--device-name "$(head -1 <<<"$gpu" | cut -d, -f1)" --require-cuda 1)
  expect_cuda=ON
else
  expect_cuda=OFF
fi
t0=$SECONDS
"$runner" "${args[@]}" "${runner_args[@]}" 2>&1 | tee "$out/run.log"
rc=${PIPESTATUS[0]}
note "the runner took $((SECONDS - t0)) s and exited with $rc"
if [[ -f $out/gpu-check.json ]]; then
  if verdict=$(cmake -DREPORT="$out/gpu-check.json" -DEXPECT_CUDA=$expect_cuda -P "$root/tools/gpu_check/check_report.cmake" 2>&1); then
    note "check_report.cmake (EXPECT_CUDA=$expect_cuda): every check present, every figure finite"
  else
    note "check_report.cmake (EXPECT_CUDA=$expect_cuda) rejects the report: $(grep -v '^CMake Error' <<<"$verdict" | tr -s ' \n' ' ')"
    ((rc)) || rc=1
  fi
fi

if [[ -f $out/gpu-check.md ]]; then
  { echo; echo "## How it ran"; echo; printf -- '- %s\n' "${notes[@]}"; } >>"$out/gpu-check.md"
  cat "$out/gpu-check.md"
fi
exit "$rc"
