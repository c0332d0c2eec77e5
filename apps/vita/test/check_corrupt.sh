#!/usr/bin/env bash
# `vita corrupt` end to end on three tiny images (colour PPM, one in a subfolder, and grey PGM):
# the ImageNet-C layout OUT/<corruption>/<severity>/<relative path> exists for the chosen types and
# severities and nothing else; a second run skips every output; one and two threads write the same
# bytes; a different seed changes the noise; the contact sheet is written.
#   check_corrupt.sh <vita> <work folder>
set -euo pipefail
vita=$1 work=$2
rm -rf "$work" && mkdir -p "$work/in/sub"
# Deterministic pixel values from bash arithmetic: P6 (colour) and P5 (grey) binaries.
write_pnm() {  # write_pnm <file> <P5|P6> <width> <height> <multiplier>
    local file=$1 magic=$2 w=$3 h=$4 m=$5 channels=1
    [ "$magic" = P6 ] && channels=3
    printf '%s\n%d %d\n255\n' "$magic" "$w" "$h" > "$file"
    local i n=$((w * h * channels)) bytes=""
    local hex
    for ((i = 0; i < n; i++)); do printf -v hex "\\x%02x" $(((i * m + i / 7) % 251)); bytes+=$hex; done
    printf "$bytes" >> "$file"
}
write_pnm "$work/in/a.ppm" P6 17 11 37
write_pnm "$work/in/sub/b.ppm" P6 9 14 53
write_pnm "$work/in/c.pgm" P5 13 8 29

run() { "$vita" corrupt --in "$work/in" --types gaussian_noise,jpeg_compression --severities 1,3 "$@"; }

run --out "$work/t1" --threads 1 --seed 7 | tee "$work/first.log"
grep -q ': 12 written, 0 skipped' "$work/first.log"
for c in gaussian_noise jpeg_compression; do
    for s in 1 3; do
        for f in a.ppm sub/b.ppm c.pgm; do test -s "$work/t1/$c/$s/$f"; done
    done
done
# nothing beyond the chosen types and severities, and no temporary files left
test "$(find "$work/t1" -type f | wc -l)" -eq 12
test ! -e "$work/t1/gaussian_noise/2"

run --out "$work/t1" --threads 1 --seed 7 | tee "$work/second.log"
grep -q ': 0 written, 12 skipped' "$work/second.log"

run --out "$work/t2" --threads 2 --seed 7 > /dev/null
diff -r "$work/t1" "$work/t2"

run --out "$work/t3" --threads 2 --seed 8 > /dev/null
if cmp -s "$work/t1/gaussian_noise/3/a.ppm" "$work/t3/gaussian_noise/3/a.ppm"; then
    echo "seeds 7 and 8 gave the same Gaussian noise"; exit 1
fi
cmp "$work/t1/jpeg_compression/3/a.ppm" "$work/t3/jpeg_compression/3/a.ppm"   # deterministic: no seed

"$vita" corrupt --in "$work/in" --contact-sheet "$work/sheet.png" > /dev/null
test -s "$work/sheet.png"

# usage errors: status 2 and one line naming the option
usage_error() {  # usage_error <text on stderr> <args ...>
    local text=$1 rc=0
    shift
    "$vita" corrupt "$@" 2> "$work/err" > /dev/null || rc=$?
    test "$rc" -eq 2 && test "$(wc -l < "$work/err")" -eq 1 && grep -qF -- "$text" "$work/err" ||
        { echo "expected status 2 and '$text' for: $*; got $rc: $(cat "$work/err")"; exit 1; }
}
usage_error "argument '--types' is 'fogg' but expected one of gaussian_noise" --in "$work/in" --out "$work/u" --types fog,fogg
usage_error "--severities: '1,6' has the item '6' outside 1..5" --in "$work/in" --out "$work/u" --severities 1,6
usage_error "--severities: '1-x' has the item '1-x', which is not a number" --in "$work/in" --out "$work/u" --severities 1-x
usage_error "--out or --contact-sheet is required" --in "$work/in"
usage_error "--in is required" --out "$work/u"
test ! -e "$work/u"
echo "check_corrupt: ok"
