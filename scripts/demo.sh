#!/usr/bin/env bash
# The main job on built-in data (a fresh Debian 12 machine): installs what is missing, builds the
# examples in Release and runs the quickstart.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
bash "$root/scripts/setup-debian.sh"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
cmake -S "$root" -B "$root/build/release" -G Ninja "${launcher[@]}" -DCMAKE_BUILD_TYPE=Release
cmake --build "$root/build/release" -j "${VITA_JOBS:-$(nproc)}" --target example_01_quickstart
"$root/build/release/examples/01_quickstart"
