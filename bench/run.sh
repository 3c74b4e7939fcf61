#!/usr/bin/env bash
# The benchmark in one command: builds what it needs in a Release build folder, then runs
# bench/driver.py, which prints Markdown tables (also written to BUILD/bench/bench.md).
#
#   bash bench/run.sh [--quick] [--runs 5] [--build build/release] [--cases horse,fandisk] [--no-cgal] [--io]
#                     [--per-core small|all|none]
#
# --quick skips the 1.25M-vertex case; --no-build uses the binaries as they are; --per-core chooses the
# cases that also run with one thread pinned to each of two CPUs (default: the small ones). The CGAL reference is
# built when CGAL is installed (scripts/install-bench-deps.sh); without it the CGAL table is left out.
# Every other option goes to bench/driver.py (python3 bench/driver.py --help).
set -euo pipefail

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=$root/build/release
build_it=1
io=0
args=("$@")
for ((i = 0; i < ${#args[@]}; ++i)); do
  case ${args[i]} in
    --build) build=${args[i + 1]:?--build needs a folder} ;;
    --build=*) build=${args[i]#--build=} ;;
    --no-build) build_it=0 ;;
    --io) io=1 ;;
  esac
done
build=$(realpath -m "$build")

if ((build_it)); then
  if [[ ! -f $build/CMakeCache.txt ]]; then
    cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
  fi
  build_type=$(sed -n 's/^CMAKE_BUILD_TYPE:[A-Z]*=//p' "$build/CMakeCache.txt")
  [[ $build_type == Release ]] || echo "bench: warning: $build is a '$build_type' build, not Release" >&2
  targets=(isoremesh_cli bench_driver_measure)
  ((io)) && targets+=(bench_io_bench)
  has_target() { cmake --build "$build" --target help | grep -q "^$1:"; }
  if [[ $(dpkg-query -W -f='${Status}' libcgal-dev 2>/dev/null) == "install ok installed" ]]; then
    # CGAL may have been installed after the folder was configured: configure again to find it.
    has_target bench_cgal_remesh || cmake "$build" >/dev/null
    has_target bench_cgal_remesh && targets+=(bench_cgal_remesh)
  fi
  cmake --build "$build" --target "${targets[@]}"
fi

exec python3 "$root/bench/driver.py" "$@" --build "$build"
