#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, -fsanitize=fuzzer,address,undefined) in build/fuzz
# and runs each for a given time on its corpus (docs/fuzzing.md).
#   scripts/fuzz.sh [--time SECONDS] [--runs N] [--smoke [--require]] [--table] [TARGET...]
# --time: seconds per target (default 60); --runs: stop a target after N executions as well
# (default: no limit). TARGETs: fuzz_npy fuzz_image ... (default: every target that was built).
# --smoke: the CI check of scripts/test.sh: replays each target's seeds and mutates them (libFuzzer
# seed 1) for --time seconds (default there: 10) and checks that docs/bad-input.md is what fuzz/bad_inputs.cpp
# prints; without clang and libFuzzer it says so and succeeds, unless --require (scripts/test.sh,
# whose set-up installs them: there a toolchain that cannot build the targets is a failure, not a
# skip that would pass CI without fuzzing).
# --table: only rewrites docs/bad-input.md from fuzz/bad_inputs.cpp.
# Corpora grow in build/fuzz/corpus/<target> (seeded by fuzz/make_seeds.py); a crashing, leaking,
# hanging or over-allocating input is written to build/fuzz/artifacts/ and the script fails.
# Environment: VITA_FUZZ_JOBS (build parallelism, default: nproc), VITA_FUZZ_FLAGS (more libFuzzer
# flags), VITA_FUZZ_TIMEOUT (seconds, wall-clock, after which one input is a hang; default 30),
# CXX (the clang, default clang++).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$root/build/fuzz
seconds= runs=-1 smoke=0 require=0 table=0 targets=()
while (($#)); do
  case $1 in
    --time) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --smoke) smoke=1; shift ;;
    --require) require=1; shift ;;
    --table) table=1; shift ;;
    -h|--help) sed -n '2,18p' "${BASH_SOURCE[0]}"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option '$1'" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done

[[ -n $seconds ]] || { ((smoke)) && seconds=10 || seconds=60; }
cxx=${CXX:-clang++}
skip_or_fail() {  # skip_or_fail MESSAGE: a missing toolchain skips the smoke run, fails otherwise
  echo "fuzz.sh: $1"
  ((smoke && !require)) && exit 0 || exit 1
}
if ! command -v "$cxx" >/dev/null || ! "$cxx" --version 2>/dev/null | grep -q clang; then
  skip_or_fail "'$cxx' is not clang; the fuzz targets need clang and libFuzzer (apt-get install clang libfuzzer-14-dev libclang-rt-14-dev)"
fi
# The runtimes of all three sanitizers: Debian's clang links them (libclang_rt.fuzzer, .asan,
# .ubsan_standalone) from libclang-rt-14-dev (compiler-rt), which it only recommends: without it
# a fresh machine's clang compiles the targets but cannot link them.
if ! probe=$(echo 'extern "C" int LLVMFuzzerTestOneInput(const char*, unsigned long) { return 0; }' |
    "$cxx" -x c++ -fsanitize=fuzzer,address,undefined -o /dev/null - 2>&1); then
  grep -m3 -E "cannot find|error" <<<"$probe" || true
  skip_or_fail "$cxx cannot link -fsanitize=fuzzer,address,undefined (apt-get install libclang-rt-14-dev libfuzzer-14-dev)"
fi
# fuzz/lsan.supp names functions, so the sanitizers must symbolize the stacks of a leak, with
# llvm-symbolizer (Debian: llvm-14, which clang does not pull in); without it no suppression
# matches and LibTorch's known leak (see "Not fixed" in docs/fuzzing.md) fails the run.
symbolizer=${ASAN_SYMBOLIZER_PATH:-$("$cxx" -print-prog-name=llvm-symbolizer)}
[[ -x $symbolizer ]] || symbolizer=$(command -v llvm-symbolizer || true)
[[ -n $symbolizer && -x $symbolizer ]] ||
  skip_or_fail "no llvm-symbolizer, which the leak suppressions of fuzz/lsan.supp need (apt-get install llvm-14)"
export ASAN_SYMBOLIZER_PATH=$symbolizer

# The suppressions of fuzz/lsan.supp name a LibTorch function, which only the slow unwinder finds
# (LibTorch has no frame pointers: the fast one stops at the first LibTorch frame, a bare address in
# libtorch_cpu.so). Unwinding slowly at every malloc made the targets 2 to 13 times slower
# (docs/fuzzing.md, "Throughput"), so it is on only for the programs that reach the suppressed leak
# (PyTorchStreamReader, through load_checkpoint). The others unwind fast: there the suppression
# cannot match, so any leak, LibTorch's included, is reported.
export LSAN_OPTIONS="suppressions=$root/fuzz/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
slow_unwind=" fuzz_checkpoint bad_inputs "
asan_options() {  # asan_options PROGRAM: its ASAN_OPTIONS
  local o=${ASAN_OPTIONS:-}
  [[ $slow_unwind == *" $1 "* ]] && o="fast_unwind_on_malloc=0${o:+:$o}"
  echo "$o"
}
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$root" CCACHE_SLOPPINESS="pch_defines,time_macros,include_file_mtime,include_file_ctime"
fi
mkdir -p "$build"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" \
  -DVITA_BUILD_FUZZ=ON -DVITA_BUILD_TESTS=OFF -DVITA_BUILD_BENCH=OFF -DVITA_BUILD_EXAMPLES=OFF -DVITA_BUILD_APPS=OFF \
  -DVITA_INSTALL=OFF >"$build.configure.log" || { cat "$build.configure.log"; exit 1; }
built=$(sed -n 's/^-- vita fuzz targets: //p' "$build.configure.log" | tr ';' ' ')
((${#targets[@]})) || read -r -a targets <<<"$built"
table_program=()
grep -q "vita fuzz: bad_inputs" "$build.configure.log" && table_program=(bad_inputs)
if ((table)); then
  ((${#table_program[@]})) || { echo "fuzz.sh: bad_inputs needs OpenCV, LibTorch and yaml-cpp" >&2; exit 1; }
  cmake --build "$build" -j "${VITA_FUZZ_JOBS:-$(nproc)}" --target bad_inputs
  ASAN_OPTIONS=$(asan_options bad_inputs) "$build/fuzz/bad_inputs" "$build/bad-inputs" | sed "s|$build/bad-inputs|.|g" >"$root/docs/bad-input.md"
  echo "fuzz.sh: wrote docs/bad-input.md"
  exit 0
fi
((smoke)) || table_program=()
cmake --build "$build" -j "${VITA_FUZZ_JOBS:-$(nproc)}" --target "${targets[@]}" "${table_program[@]}"

python3 "$root/fuzz/make_seeds.py" "$build/seeds"
mkdir -p "$build/artifacts"
failed=()
for t in "${targets[@]}"; do
  corpus=$build/corpus/$t
  mkdir -p "$corpus"
  # The smoke run of CI mutates from a fixed seed, so that a fresh clone explores the same inputs
  # every time (a finding there is a reproducible failure, not a flaky one); campaigns draw seeds.
  seed=()
  ((smoke)) && seed=(-seed=1)
  echo "=== fuzz.sh: $t for ${seconds} s"
  # -malloc_limit_mb: an input of at most 16 KB that makes a reader allocate 256 MB at once is an
  # unbounded allocation (a declared size not checked against the bytes available).
  # shellcheck disable=SC2086
  if ! ASAN_OPTIONS=$(asan_options "$t") "$build/fuzz/$t" "${seed[@]}" -max_total_time="$seconds" -runs="$runs" -max_len=16384 -timeout="${VITA_FUZZ_TIMEOUT:-30}" \
      -rss_limit_mb=2048 -malloc_limit_mb=256 -print_final_stats=1 -artifact_prefix="$build/artifacts/$t-" \
      ${VITA_FUZZ_FLAGS:-} "$corpus" "$build/seeds/$t" 2>"$build/$t.log"; then
    grep -E "ERROR|SUMMARY|runtime error|Test unit written" "$build/$t.log" >&2 || tail -20 "$build/$t.log" >&2
    failed+=("$t")
  fi
  grep -E "^stat::(number_of_executed_units|average_exec_per_sec)|^#[0-9]+.*(DONE|cov:)" "$build/$t.log" | tail -3
done
if ((${#table_program[@]})); then
  echo "=== fuzz.sh: docs/bad-input.md against fuzz/bad_inputs.cpp"
  # (the scratch folder, named in a message as a whole, is shown as '.')
  if ! ASAN_OPTIONS=$(asan_options bad_inputs) "$build/fuzz/bad_inputs" "$build/bad-inputs" | sed "s|$build/bad-inputs|.|g" >"$build/bad-input.md" ||
      ! diff -u "$root/docs/bad-input.md" "$build/bad-input.md" >"$build/bad-input.diff"; then
    head -40 "$build/bad-input.diff" >&2
    echo "fuzz.sh: docs/bad-input.md is not what the readers say (or a reader threw a non-vita error):" \
         "regenerate it with scripts/fuzz.sh --table" >&2
    failed+=(bad_inputs)
  fi
fi
if ((${#failed[@]})); then
  echo "fuzz.sh: FAILED: ${failed[*]} (inputs in $build/artifacts, logs in $build/<target>.log)" >&2
  exit 1
fi
echo "fuzz.sh: ${#targets[@]} targets, no crash, leak, hang or over-allocation"
