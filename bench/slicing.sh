#!/usr/bin/env bash
# Mesh slicing (--slice, ALGORITHM.md §11) on the CAD meshes, with both relocation methods: one run
# per row on one thread, printing a Markdown table of CPU time (user + system of the whole run, which
# a loaded machine disturbs less than wall time), the slice and relax stage times, the faces of the
# reference mesh R, and the quality figures of `isoremesh stats OUT --ref IN --features 40`.
# usage: bench/slicing.sh [BUILD_DIR] [SHARED_DIR] [remesh options for every run, e.g. --seed 2]
#        SLICE_OPTIONS="--slice-spacing 1" bench/slicing.sh ...   (added to the --slice runs)
set -euo pipefail
build=${1:-build/release}
shared=${2:-../shared}
shift $(( $# > 2 ? 2 : $# ))
extra=("$@")
bin=$build/isoremesh
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

cases=(
  "fandisk.obj 4000"
  "couplingdown.off 2000"
  "openscad_logo.off 3000"
)
echo "| input → N | relocation | slicing | CPU (s) | slice (s) | relax (s) | faces of R | Avg∠ | Min∠ | < 30° | Hausdorff (e-3 diag) | feature dist. (e-3 diag) | corners kept |"
echo "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"
for c in "${cases[@]}"; do
  read -r file n <<<"$c"
  input=$shared/meshes/$file
  [[ -f $input ]] || { echo "| $file → $n | skipped | | | | | | | | | | | |"; continue; }
  for relocation in trace patch; do
    for slice in off on; do
      flags=(--features 40 --relocation "$relocation" --threads 1 -q --report "$out/r.json" ${extra[@]+"${extra[@]}"})
      # shellcheck disable=SC2206
      [[ $slice == on ]] && flags+=(--slice ${SLICE_OPTIONS:-})
      result=$out/result.ply
      if ! /usr/bin/time -f "%U %S" -o "$out/time" "$bin" remesh "$input" "$result" -n "$n" "${flags[@]}"; then
        echo "| $file → $n | $relocation | $slice | FAILED | | | | | | | | | |"; continue
      fi
      "$bin" stats "$result" --ref "$input" --json --features 40 >"$out/s.json"
      python3 - "$out/s.json" "$out/r.json" "$out/time" "$file" "$n" "$relocation" "$slice" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); r = json.load(open(sys.argv[2]))
user, system = map(float, open(sys.argv[3]).read().split()[-2:])
file, n, relocation, slice_ = sys.argv[4:8]
m, d, t = s["mesh"], s["distance"], r["timings_seconds"]
assert m["vertices"] == int(n) and s["same_topology"], "count or topology"
fd = s.get("feature_distance")
fdist = f"{1e3 * fd['relative']:.2f}" if fd and fd.get("relative") is not None else "-"
corners = f"{fd['reference_corners_kept']}/{fd['reference_corners']}" if fd else "-"
faces = r["slice"]["faces_after"] if "slice" in r else r["input"]["faces"]
slice_time = f"{t['slice']:.3f}" if "slice" in t else "–"
print(f"| {file} → {n} | {relocation} | {slice_} | {user + system:.2f} | {slice_time} | {t['relax']:.2f} | {faces} | "
      f"{m['avg_min_angle_deg']:.2f} | {m['min_angle_deg']:.2f} | {100 * m['share_min_angle_below_30']:.2f}% | "
      f"{1e3 * d['relative_hausdorff']:.2f} | {fdist} | {corners} |")
PY
    done
  done
done
