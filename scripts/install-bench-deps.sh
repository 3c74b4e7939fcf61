#!/usr/bin/env bash
# Installs the benchmark-only dependency: CGAL 5.5 (Debian 12's header-only libcgal-dev), the reference
# that bench/run.sh compares against. Neither the library, the CLI, the tests nor CI need it. Idempotent;
# runs as root, or through sudo when available.
set -euo pipefail

packages=(libcgal-dev)  # CGAL::Polygon_mesh_processing::isotropic_remeshing (pulls in GMP, MPFR, Boost)

missing=()
for package in "${packages[@]}"; do
  if [[ $(dpkg-query -W -f='${Status}' "$package" 2>/dev/null) != "install ok installed" ]]; then
    missing+=("$package")
  fi
done
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-bench-deps: ${packages[*]} installed"
  exit 0
fi

sudo=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-bench-deps: run as root (missing: ${missing[*]})" >&2; exit 1; }
  sudo=(sudo)
fi
echo "install-bench-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
