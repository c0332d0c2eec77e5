#!/usr/bin/env bash
# What the vita program loads (docs/performance.md, "Start-up"): the program links neither OpenCV
# nor LibTorch (ldd); `vita --version`, `vita --help` and a usage error load neither, nor any
# module of commands (LD_DEBUG=files, which names every library the dynamic linker opens); a command
# that needs OpenCV loads vita-opencv-commands.so and OpenCV but no LibTorch, and a torch command
# loads vita-torch-commands.so and LibTorch.
#   loads_modules.sh <vita> <work folder> <with torch: 0|1>
set -u
vita=$1 work=$2 with_torch=$3
rm -rf "$work" && mkdir -p "$work" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

if ldd "$vita" | grep -E 'libopencv|libtorch|libc10' > "$work/ldd.log"; then
    fail "the program links OpenCV or LibTorch:"; cat "$work/ldd.log"
fi

# loads <command line>: the libraries it opens, one per line, in $work/loaded.log
loads() {
    LD_DEBUG=files "$vita" "$@" 2>&1 >/dev/null | sed -n 's/^[[:space:]]*[0-9]*:[[:space:]]*file=\([^ ]*\) .*/\1/p' > "$work/loaded.log"
    [ -s "$work/loaded.log" ] || fail "LD_DEBUG=files names no library for 'vita $*'"
}
# expect_loaded <yes|no> <pattern> <what> -- <command line>
expect_loaded() {
    local want=$1 pattern=$2 what=$3
    shift 4
    loads "$@"
    if grep -q -- "$pattern" "$work/loaded.log"; then
        [ "$want" = yes ] && echo "ok: 'vita $*' loads $what" || fail "'vita $*' loads $what: $(grep -- "$pattern" "$work/loaded.log" | head -3 | tr '\n' ' ')"
    else
        [ "$want" = no ] && echo "ok: 'vita $*' does not load $what" || fail "'vita $*' does not load $what"
    fi
}

for args in "--version" "--help" "no-such-command" ""; do
    # shellcheck disable=SC2086  # an empty command line is no argument
    expect_loaded no 'libopencv' OpenCV -- $args
    # shellcheck disable=SC2086
    expect_loaded no 'libtorch\|libc10' LibTorch -- $args
    # shellcheck disable=SC2086
    expect_loaded no 'vita-.*-commands\.so' "a module of commands" -- $args
done
"$vita" --help > "$work/help.log"
for c in synth corrupt data pseudo-labels; do
    grep -q "^  $c " "$work/help.log" || fail "'vita --help' does not list $c"
done

expect_loaded yes 'vita-opencv-commands\.so' "its module" -- synth --help
expect_loaded yes 'libopencv_imgcodecs' OpenCV -- synth --help
expect_loaded no 'libtorch\|libc10' LibTorch -- synth --help
expect_loaded no 'vita-torch-commands\.so' "the torch module" -- data check --help

if [ "$with_torch" = 1 ]; then
    for c in model train; do
        grep -q "^  $c " "$work/help.log" || fail "'vita --help' does not list $c"
    done
    expect_loaded yes 'vita-torch-commands\.so' "its module" -- model --help
    expect_loaded yes 'libtorch' LibTorch -- model --help
    expect_loaded no 'vita-opencv-commands\.so' "the OpenCV module" -- model --help
fi

[ "$failures" -eq 0 ] || { echo "$failures failure(s)"; exit 1; }
