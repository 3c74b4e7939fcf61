#!/usr/bin/env bash
# Installs the Debian 12 packages isoremesh needs to build, test and benchmark. Idempotent: when
# everything is already installed it changes nothing and needs no network. Runs as root, or
# through sudo when available.
set -euo pipefail

packages=(
  build-essential cmake ninja-build  # compiler (g++ 12), CMake 3.25, Ninja
  libfmt-dev                         # formatting (g++ 12 has no std::format)
  libcli11-dev                       # the command-line tool's parser
  nlohmann-json3-dev                 # JSON reports of the CLI
  libtbb-dev                         # parallel loops (oneTBB)
  libmeshoptimizer-dev               # Tipsify vertex-cache ordering
  libeigen3-dev                      # sparse solver of the patch relocation
  libgtest-dev libgmock-dev          # tests (GTest's CMake package also wants gmock)
  libbenchmark-dev                   # benchmarks
)

missing=()
for package in "${packages[@]}"; do
  if [[ $(dpkg-query -W -f='${Status}' "$package" 2>/dev/null) != "install ok installed" ]]; then
    missing+=("$package")
  fi
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages are installed"
  exit 0
fi

sudo=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: run as root (missing: ${missing[*]})" >&2; exit 1; }
  sudo=(sudo)
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
