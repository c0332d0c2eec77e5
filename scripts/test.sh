#!/usr/bin/env bash
# The whole test suite on a fresh Debian 12 machine: installs what is missing, configures, builds
# and runs ctest in two configurations:
#   1. build/release   Release, LibTorch backend and model when LibTorch is installed (AUTO), then
#                      the Python tests (tests/python/, pytest) on its module build/release/python
#   2. build/sanitize  Debug + AddressSanitizer/UndefinedBehaviorSanitizer, VITA_WITH_TORCH=OFF: the
#                      core tests and examples (header, package and compile-fail checks run in 1)
#   3. build/fuzz      the libFuzzer targets of fuzz/ (clang), each run for VITA_FUZZ_SMOKE_S seconds
#                      (default 10) on its seed corpus: scripts/fuzz.sh --smoke --require (the set-up
#                      installs clang and its runtimes, so a toolchain that cannot link the targets
#                      fails the run instead of skipping the fuzz configuration)
# Environment: VITA_TEST_CONFIGS="release sanitize fuzz" (the default) selects the configurations,
#              VITA_JOBS (default: nproc) the build parallelism.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
phases=()
started=$SECONDS
phase() {  # phase NAME COMMAND...: runs the command and records how long it took
  local name=$1 t0=$SECONDS
  shift
  "$@"
  phases+=("$(printf '%-28s %5d s' "$name" $((SECONDS - t0)))")
}
report() {
  echo "=== vita tests: time per phase"
  printf '  %s\n' "${phases[@]}"
  printf '  %-28s %5d s\n' total $((SECONDS - started))
}
trap report EXIT
pytest_release() {  # the Python tests on the release build's module (pytest's 5, no tests collected, fails too)
  local python
  python=$(sed -n 's/^Python3_EXECUTABLE:FILEPATH=//p' "$root/build/release/CMakeCache.txt")
  PYTHONPATH="$root/build/release/python" "$python" -m pytest -q -p no:cacheprovider "$root/tests/python" || {
    local rc=$?
    ((rc == 5)) && echo "vita tests: pytest collected no tests in tests/python" >&2
    return "$rc"
  }
}
phase "set-up (apt)" bash "$root/scripts/setup-debian.sh"
jobs=${VITA_JOBS:-$(nproc)}
configs=${VITA_TEST_CONFIGS:-release sanitize fuzz}
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  # Hits across clones in different folders, and for the precompiled torch header.
  export CCACHE_BASEDIR="$root" CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime"
fi

for config in $configs; do
  if [[ $config == fuzz ]]; then
    echo "=== vita tests: fuzz"
    phase "fuzz: build + smoke" env VITA_FUZZ_JOBS="$jobs" bash "$root/scripts/fuzz.sh" --smoke --require --time "${VITA_FUZZ_SMOKE_S:-10}"
    continue
  fi
  case $config in
    release)  args=(-DCMAKE_BUILD_TYPE=Release -DVITA_WITH_TORCH=AUTO) ;;
    sanitize) args=(-DCMAKE_BUILD_TYPE=Debug -DVITA_SANITIZE=ON -DVITA_WITH_TORCH=OFF -DVITA_BUILD_BENCH=OFF
                   -DVITA_BUILD_CHECKS=OFF -DVITA_BUILD_APPS=OFF) ;;
    *) echo "unknown configuration '$config' (release, sanitize, fuzz)" >&2; exit 2 ;;
  esac
  echo "=== vita tests: $config"
  phase "$config: configure" cmake -S "$root" -B "$root/build/$config" -G Ninja "${launcher[@]}" "${args[@]}"
  phase "$config: build" cmake --build "$root/build/$config" -j "$jobs"
  phase "$config: ctest" ctest --test-dir "$root/build/$config" --output-on-failure -j "$jobs"
  if [[ $config == release ]]; then
    if compgen -G "$root/build/release/python/vita/_vita*.so" >/dev/null; then
      phase "python: pytest" pytest_release
    elif [[ ${VITA_WITH_TORCH:-AUTO} != OFF ]]; then
      echo "vita tests: the release build has no Python module (see its configure output)" >&2
      exit 1
    fi
  fi
done
