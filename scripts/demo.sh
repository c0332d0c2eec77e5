#!/usr/bin/env bash
# The main job on built-in data (a fresh Debian 12 machine): installs what is missing, builds the
# `vita` program in Release and runs the synthetic benchmark: `vita synth` renders a small
# procedural off-road dataset (RGB, exact depth and geometry, semantics, several annotators, a
# simulated depth teacher), then `--evaluate` computes the paper's geometric pseudo-labels on the
# teacher depth, prints how well the pseudo slope and elevation risks recover the true geometry and
# writes a Fig. 3-style panel. Output: build/demo-synth/ (evaluation.json, figure_geometry.png,
# contact_sheet.png). Environment: VITA_DEMO_SCENES (default 40), VITA_JOBS.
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
out="$root/build/demo-synth"
rm -rf "$out"
"$root/build/release/bin/vita" synth --out "$out" --scenes "${VITA_DEMO_SCENES:-40}" --size 256 --seed 3 --evaluate
echo "demo: results in $out (evaluation.json, figure_geometry.png, contact_sheet.png)"
