#!/usr/bin/env bash
# Sets quadsim up on a Debian machine: installs the Debian packages it needs when
# any is missing (idempotent; apt-get as root, or through sudo), then configures
# and builds a Release build in build/, with the executable at build/quadsim.
#
#   scripts/setup.sh            install what is missing, build
#   BUILD_DIR=other scripts/setup.sh
set -euo pipefail

cd "$(dirname "${BASH_SOURCE[0]}")/.."
build_dir=${BUILD_DIR:-build}

packages=(
  g++ cmake make ninja-build pkg-config dpkg-dev
  libeigen3-dev libyaml-cpp-dev libcli11-dev libfmt-dev libhdf5-dev
  libsleef-dev libpagmo-dev libtbb-dev libboost-serialization-dev libboost-math-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-numpy python3-h5py python3-matplotlib python3-yaml time hyperfine
  parallel clang libclang-rt-dev
  lintian man-db bash-completion hdf5-tools
)

missing=()
for package in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$package")
  fi
done

if ((${#missing[@]} > 0)); then
  echo "setup: installing ${missing[*]}" >&2
  if [[ $(id -u) -eq 0 ]]; then
    apt_get=(apt-get)
  else
    apt_get=(sudo apt-get)
  fi
  "${apt_get[@]}" update -qq
  DEBIAN_FRONTEND=noninteractive "${apt_get[@]}" install -y -qq --no-install-recommends "${missing[@]}"
fi

cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release -DQUADSIM_BUILD_BENCHMARKS=ON
cmake --build "$build_dir" -j "$(nproc)"
