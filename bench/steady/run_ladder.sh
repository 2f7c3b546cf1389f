#!/usr/bin/env bash
# The steady-state benchmark: every case of cases/steady (or those given) through the DEM to its
# end (or to steady state, with run/until_steady), then calibrated from the first 5 %, 10 % and
# 20 % of the run, predicted in steady mode and compared with the DEM's steady profile
# (granseg compare --steady). Times every stage. Results: OUT/<case>/{dem.h5, closure_f*.json,
# compare_f*.{h5,txt}, times.txt}; then bench/steady/summarise.py OUT writes the tables.
#
# Usage: bash bench/steady/run_ladder.sh BUILD OUT [CASE.json ...]
#   THREADS (default 1)  DEM threads
#   REUSE=1              keep an existing OUT/<case>/dem.h5 instead of running the DEM again
#   FRACTIONS            default "0.05 0.1 0.2"
set -euo pipefail
build=${1:?usage: run_ladder.sh BUILD OUT [CASE.json ...]}
out=${2:?usage: run_ladder.sh BUILD OUT [CASE.json ...]}
shift 2
here=$(cd "$(dirname "$0")/../.." && pwd)
cases=("$@")
if ((${#cases[@]} == 0)); then cases=("$here"/cases/steady/*.json); fi
granseg=$(cd "$build" && pwd)/granseg
threads=${THREADS:-1}
fractions=${FRACTIONS:-"0.05 0.1 0.2"}
mkdir -p "$out"
now() { date +%s.%N; }
for case in "${cases[@]}"; do
  name=$(basename "$case" .json)
  dir="$out/$name"
  mkdir -p "$dir"
  if [[ "${REUSE:-0}" == 1 && -f "$dir/dem.h5" ]]; then
    echo "$name: reusing $dir/dem.h5"
    grep '^dem_seconds' "$dir/times.txt" > "$dir/times.tmp" 2>/dev/null || true
    mv "$dir/times.tmp" "$dir/times.txt"
  else
    : > "$dir/times.txt"
    t0=$(now)
    "$granseg" dem "$case" -o "$dir/dem.h5" --threads "$threads" 2> "$dir/dem.log"
    t1=$(now)
    echo "dem_seconds $(echo "$t1 - $t0" | bc)" >> "$dir/times.txt"
  fi
  for f in $fractions; do
    printf '{"schema": 1, "name": "%s_f%s", "seed": 1, "report": {"fit_fraction": %s}}\n' "$name" "$f" "$f" > "$dir/report_f$f.json"
    t0=$(now)
    "$granseg" calibrate "$dir/dem.h5" --case "$dir/report_f$f.json" -o "$dir/closure_f$f.json" > "$dir/calibrate_f$f.txt" 2>&1
    t1=$(now)
    if "$granseg" compare "$dir/report_f$f.json" "$dir/closure_f$f.json" "$dir/dem.h5" --steady \
         -o "$dir/compare_f$f.h5" > "$dir/compare_f$f.txt" 2>&1; then
      t2=$(now)
      echo "calibrate_seconds_f$f $(echo "$t1 - $t0" | bc)" >> "$dir/times.txt"
      echo "compare_seconds_f$f $(echo "$t2 - $t1" | bc)" >> "$dir/times.txt"
      echo "$name f=$f: $(grep -A1 '^law ' "$dir/compare_f$f.txt" | tail -1)"
    else
      echo "$name f=$f: compare failed: $(tail -1 "$dir/compare_f$f.txt")"
    fi
  done
done
