#!/usr/bin/env bash
# Trace against patch relocation on the benchmark cases (README "Relocation"): for each, three
# one-thread runs (median whole-run user CPU and relaxation time) and one two-thread run, peak
# memory, the patch cache's hits and misses, the quality of the one-thread output, and whether
# the one- and two-thread outputs are byte-identical. Prints a Markdown table.
# usage: bench/relocation.sh [BUILD_DIR] [SHARED_DIR] [CASE ...]   (CASE: "file N [options]")
set -euo pipefail
build=${1:-build/release}
shared=${2:-../shared}
shift $(($# < 2 ? $# : 2))
bin=$build/isoremesh
cases=("$@")
if ((${#cases[@]} == 0)); then
  cases=("horse.ply 6000" "fandisk.obj 4000 --features 40" "igea.off 10000" "mannequin.off 5000")
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

json() { python3 -c "import json,sys; r=json.load(open(sys.argv[1])); print(eval(sys.argv[2]))" "$@"; }
median() { printf '%s\n' "$@" | sort -g | sed -n "$((($# + 1) / 2))p"; }

echo "| input → N | relocation | run CPU, 1 thread (s) | relax, 1 thread (s) | relax, 2 threads (s) | peak RSS (MiB) | hits / misses | Avg∠ | Min∠ | Hausdorff (e-3 diag) | 1 = 2 threads |"
echo "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---|"
for c in "${cases[@]}"; do
  read -r file n opts <<<"$c"
  input=$shared/meshes/$file
  if [[ ! -f $input ]]; then echo "| $file | skipped | | | | | | | | | |"; continue; fi
  for method in trace patch; do
    cpu=() relax=() rss=0
    for _ in 1 2 3; do
      # shellcheck disable=SC2086
      /usr/bin/time -f "%U %M" -o "$out/time" "$bin" remesh "$input" "$out/one.ply" -n "$n" ${opts:-} \
        --relocation "$method" --threads 1 -q --report "$out/one.json"
      read -r user kib <"$out/time"
      cpu+=("$user")
      rss=$((kib > rss ? kib : rss))
      relax+=("$(json "$out/one.json" "r['timings_seconds']['relax']")")
    done
    # shellcheck disable=SC2086
    "$bin" remesh "$input" "$out/two.ply" -n "$n" ${opts:-} --relocation "$method" --threads 2 -q \
      --report "$out/two.json"
    cache="–"
    [[ $method == patch ]] &&
      cache=$(json "$out/one.json" "'{} / {}'.format(r['relax']['patch_cache']['hits'], r['relax']['patch_cache']['misses'])")
    "$bin" stats "$out/one.ply" --ref "$input" --json >"$out/stats.json"
    quality=$(json "$out/stats.json" "'{:.2f} | {:.2f} | {:.2f}'.format(r['mesh']['avg_min_angle_deg'], r['mesh']['min_angle_deg'], r['distance']['relative_hausdorff'] * 1e3)")
    same=no
    cmp -s "$out/one.ply" "$out/two.ply" && same=yes
    printf '| %s → %s%s | %s | %.2f | %.2f | %.2f | %d | %s | %s | %s |\n' "${file%.*}" "$n" "${opts:+ ($opts)}" \
      "$method" "$(median "${cpu[@]}")" "$(median "${relax[@]}")" "$(json "$out/two.json" "r['timings_seconds']['relax']")" \
      $((rss / 1024)) "$cache" "$quality" "$same"
  done
done
