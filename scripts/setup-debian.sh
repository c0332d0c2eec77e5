#!/usr/bin/env bash
# Installs the Debian 12 packages that vita's build, tests, benchmarks and demo need (as root, or
# with sudo). Idempotent: packages already present are not reinstalled and apt is not touched at all.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev xtensor-dev xtl-dev libxsimd-dev
  catch2 libbenchmark-dev libcli11-dev nlohmann-json3-dev libyaml-cpp-dev libfmt-dev
  libopencv-dev zlib1g-dev
  libtorch-dev libopenblas0-pthread        # LibTorch calls the system BLAS: OpenBLAS, not the reference BLAS
  libgloo-dev                              # headers of the Gloo that LibTorch links: c10d's ProcessGroupGloo (vita/nn/distributed)
  python3-torch python3-numpy              # optional reference rows in bench/ and fixture cross-checks
  python3-dev pybind11-dev python3-pytest python3-tqdm  # the Python module vita (python/), its tests and examples
  # the fuzz targets of fuzz/ (scripts/fuzz.sh; test.sh's fuzz configuration); clang only
  # recommends libclang-rt-14-dev (the sanitizer and libFuzzer runtimes) and llvm-14 (llvm-symbolizer,
  # which the leak suppressions need)
  clang libfuzzer-14-dev libclang-rt-14-dev llvm-14
)
if [[ "${VITA_WITH_TORCH:-AUTO}" == "OFF" ]]; then
  packages=("${packages[@]/libtorch-dev/}")
  packages=("${packages[@]/libgloo-dev/}")
  packages=("${packages[@]/python3-torch/}")
  packages=("${packages[@]/pybind11-dev/}")
fi

missing=()
for p in "${packages[@]}"; do
  [[ -z "$p" ]] && continue
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "vita setup: installing ${missing[*]}"
  SUDO=""
  [[ $(id -u) -ne 0 ]] && SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "vita setup: all Debian packages present"
fi
