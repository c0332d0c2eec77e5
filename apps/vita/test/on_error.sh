#!/usr/bin/env bash
# `vita pseudo-labels --on-error skip|stop` on a dataset with one good image and one of each
# content cause (empty traversable mask, one row of ground: a degenerate plane, no valid depth):
# skip labels the good one, counts the others by cause and exits 0; stop (the default) exits 1
# naming the first failing file; a corrupt file stops in either mode.
#   on_error.sh <vita> <work folder>
set -u
vita=$1 work=$2
rm -rf "$work" && mkdir -p "$work/depth" "$work/labels" || exit 1
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# 8x10 maps as .npy (the standard library writes the format: magic, header, raw little-endian data)
python3 - "$work" <<'PY' || exit 1
import struct, sys
rows, cols = 8, 10
def npy(path, descr, fmt, values):
    header = "{'descr': '%s', 'fortran_order': False, 'shape': (%d, %d), }" % (descr, rows, cols)
    header += " " * ((64 - (10 + len(header) + 1) % 64) % 64) + "\n"
    with open(path, "wb") as f:
        f.write(b"\x93NUMPY\x01\x00" + struct.pack("<H", len(header)) + header.encode())
        f.write(struct.pack("<%d%s" % (rows * cols, fmt), *values))
ramp = [1.0 + 0.01 * r + 0.02 * c for r in range(rows) for c in range(cols)]  # a plane in (u, v, 1/z)
ones = [1] * (rows * cols)
root = sys.argv[1]
for stem, depth, mask in [("a_good", ramp, ones),
                          ("b_empty", ramp, [0] * (rows * cols)),
                          ("c_row", ramp, [1 if i // cols == 5 else 0 for i in range(rows * cols)]),
                          ("d_nodepth", [0.0] * (rows * cols), ones)]:
    npy("%s/depth/%s.npy" % (root, stem), "<f4", "f", depth)
    npy("%s/labels/%s.npy" % (root, stem), "|u1", "B", mask)
PY
run() {  # run <out folder> <options...>: stdout to <out>.log, stderr to <out>.err, status in $rc
    local out=$1
    shift
    "$vita" pseudo-labels --depth "$work/depth" --labels "$work/labels" --depth-kind inverse_depth \
        --threads 1 --out "$out" "$@" > "$out.log" 2> "$out.err"
    rc=$?
}

run "$work/skip" --on-error skip
[ "$rc" -eq 0 ] || fail "--on-error skip exited $rc: $(cat "$work/skip.err")"
grep -q "^skipped 3: degenerate ground plane 1, empty traversable mask 1, no valid depth 1$" "$work/skip.log" ||
    fail "--on-error skip did not count the causes: $(cat "$work/skip.log")"
grep -q ": 1 labelled, 0 skipped (outputs exist), 3 skipped on error, 0 failed" "$work/skip.log" ||
    fail "--on-error skip summary: $(head -1 "$work/skip.log")"
[ -s "$work/skip/a_good_slope.npy" ] || fail "--on-error skip did not label a_good"
[ ! -e "$work/skip/b_empty_slope.npy" ] || fail "--on-error skip wrote b_empty"
grep -q '"empty traversable mask": 1' "$work"/skip/pseudo_labels_summary_0_of_1.json ||
    fail "the JSON summary lacks the causes"

for mode in stop default; do
    if [ $mode = stop ]; then run "$work/$mode" --on-error stop; else run "$work/$mode"; fi
    [ "$rc" -eq 1 ] || fail "--on-error $mode exited $rc"
    grep -q "stopped on image b_empty: depth map '$work/depth/b_empty.npy': argument 'traversable' marks 0 pixels" \
        "$work/$mode.err" || fail "--on-error $mode does not name the file: $(cat "$work/$mode.err")"
    grep -q "2 not started" "$work/$mode.log" || fail "--on-error $mode went on: $(head -1 "$work/$mode.log")"
done

printf 'not a numpy file' > "$work/depth/b_corrupt.npy"
cp "$work/labels/a_good.npy" "$work/labels/b_corrupt.npy"
run "$work/corrupt" --on-error skip
[ "$rc" -eq 1 ] || fail "a corrupt file under --on-error skip exited $rc"
grep -q "stopped on image b_corrupt: depth map '$work/depth/b_corrupt.npy': '$work/depth/b_corrupt.npy' is not a .npy file (bad magic)" \
    "$work/corrupt.err" || fail "the corrupt file is not named: $(cat "$work/corrupt.err")"

[ "$failures" -eq 0 ] || { echo "$failures --on-error checks failed"; exit 1; }
echo "every --on-error check passed"
