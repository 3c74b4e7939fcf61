#!/usr/bin/env bash
# Runs the issues' acceptance cases once each and prints a Markdown table of the figures they ask
# for: exact count, topology, Avg∠ / Min∠, Hausdorff (relative to the input's bounding-box
# diagonal, measured by `isoremesh stats OUT --ref IN`), feature distance and corners kept, and the
# wall time of the whole `isoremesh remesh` run. Timing here is one run; bench/run.sh gives medians.
# usage: bench/acceptance.sh [BUILD_DIR] [SHARED_DIR]
set -euo pipefail
build=${1:-build/release}
shared=${2:-../shared}
bin=$build/isoremesh
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

cases=(
  "horse.ply 6000"
  "igea.off 10000"
  "mannequin.off 5000"
  "fandisk.obj 4000 --features 40"
  "camelhead.off 3800"
  "cylinder_open.off 1200"
  "couplingdown.off 2000 --features 40"
  "openscad_logo.off 3000 --features 40"
  "bones.off 3000"
  "fertility.off 5000"
)
echo "| input | N | options | time (s) | V ok | topology | Avg∠ | Min∠ | < 30° | Hausdorff (e-3 diag) | feature dist. (e-3 diag) | corners kept |"
echo "|---|---:|---|---:|---|---|---:|---:|---:|---:|---:|---:|"
for c in "${cases[@]}"; do
  read -r file n opts <<<"$c"
  input=$shared/meshes/$file
  if [[ ! -f $input ]]; then echo "| $file | $n | ${opts:-} | skipped | | | | | | | | |"; continue; fi
  result=$out/${file%.*}.ply
  start=$(date +%s%N)
  # shellcheck disable=SC2086
  if ! "$bin" remesh "$input" "$result" -n "$n" ${opts:-} -q --report "$out/r.json"; then
    echo "| $file | $n | ${opts:-} | FAILED | | | | | | | | |"; continue
  fi
  seconds=$(( ($(date +%s%N) - start) / 1000000 ))
  feature_flags=()
  [[ ${opts:-} == *--features* ]] && feature_flags=(--features 40)
  "$bin" stats "$result" --ref "$input" --json "${feature_flags[@]}" >"$out/s.json"
  python3 - "$out/s.json" "$file" "$n" "${opts:-}" "$seconds" <<'PY'
import json, sys
s = json.load(open(sys.argv[1])); file, n, opts, seconds = sys.argv[2:6]
m, d = s["mesh"], s["distance"]
v_ok = "yes" if m["vertices"] == int(n) else f"no ({m['vertices']})"
topo = "same" if s["same_topology"] else "DIFFERENT"
fd = s.get("feature_distance")
fdist = f"{1e3 * fd['relative']:.2f}" if fd and fd.get("relative") is not None else "-"
corners = f"{fd['reference_corners_kept']}/{fd['reference_corners']}" if fd else "-"
print(f"| {file} | {n} | {opts} | {int(seconds) / 1000:.2f} | {v_ok} | {topo} | {m['avg_min_angle_deg']:.2f} | "
      f"{m['min_angle_deg']:.2f} | {100 * m['share_min_angle_below_30']:.2f}% | {1e3 * d['relative_hausdorff']:.2f} | {fdist} | {corners} |")
PY
done
