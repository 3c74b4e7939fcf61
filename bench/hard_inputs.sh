#!/usr/bin/env bash
# Worst cases of the pipeline's steps on generated inputs (bench/hard_inputs.py): the apexes of
# very wide fans, a boundary whose every vertex is a corner, a long box of twelve triangles. One
# run per case and binary (2 threads), with a time limit; prints a Markdown table of wall time,
# peak memory, the stage times from --report and whether the run kept the count and topology.
# usage: bench/hard_inputs.sh [BUILD_DIR] [OTHER_ISOREMESH_BINARY_TO_COMPARE]
#        LIMIT=120 (seconds per run)
set -euo pipefail
build=${1:-build/release}
other=${2:-}
limit=${LIMIT:-120}
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

binaries=("$build/isoremesh")
[[ -n $other ]] && binaries+=("$other")
json() { python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print($2)" "$1"; }

echo "| input → N | binary | wall (s) | peak RSS (MiB) | pre-process (s) | resample (s) | relax (s) | snap (s) | exact N, same topology |"
echo "|---|---|---:|---:|---:|---:|---:|---:|---|"
python3 "$root/bench/hard_inputs.py" "$out" | while read -r file n options; do
  for bin in "${binaries[@]}"; do
    rm -f "$out/r.json"
    # shellcheck disable=SC2086
    if /usr/bin/time -f "%e %M" -o "$out/time" timeout "$limit" "$bin" remesh "$out/$file" "$out/o.ply" -n "$n" \
      $options --quiet --report "$out/r.json" >/dev/null 2>"$out/err"; then
      read -r wall kib <"$out/time"
      stages=$(json "$out/r.json" "'{:.3f} | {:.3f} | {:.3f} | {:.3f}'.format(r['timings_seconds']['pre-process'], r['timings_seconds']['resample'], r['timings_seconds']['relax'], r['relax']['phases_seconds']['snap'])")
      ok=$(json "$out/r.json" "'yes' if r['output']['vertices'] == $n and r['same_topology'] else 'no'")
      echo "| $file → $n | $bin | $wall | $((kib / 1024)) | $stages | $ok |"
    else
      echo "| $file → $n | $bin | > $limit (stopped) or failed: $(head -c 120 "$out/err" | tr '\n|' '  ') | | | | | | |"
    fi
  done
done
