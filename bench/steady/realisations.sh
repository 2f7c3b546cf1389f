#!/usr/bin/env bash
# Realisations in the steady prediction's band: one scene run with several seeds, calibrated on
# the ensemble (its parameters then carry the jackknife error over realisations, which the band
# takes) and on each seed alone, every closure compared with the ensemble's DEM steady profile
# (errors over realisations). Says whether the band's misses on the ladder are noise that more
# runs would cover, or bias.
#
# Usage: bash bench/steady/realisations.sh BUILD OUT NAME DEM.h5 DEM.h5 DEM.h5 [...]
#   FRACTION (default 0.1)  the fit window
# Writes OUT/NAME/{ensemble,seed_K}.{json,h5,txt}; the law-average rows then come from
#   /usr/bin/python3 bench/steady/summarise.py OUT --markdown OUT/realisations.md
set -euo pipefail
build=${1:?usage: realisations.sh BUILD OUT NAME DEM.h5 DEM.h5 DEM.h5 ...}
out=${2:?usage}
name=${3:?usage}
shift 3
(($# >= 3)) || { echo "realisations.sh: give at least 3 DEM files (a jackknife over realisations needs 3)" >&2; exit 2; }
granseg=$(cd "$build" && pwd)/granseg
f=${FRACTION:-0.1}
dir="$out/$name"
mkdir -p "$dir"
report="$dir/report.json"
printf '{"schema": 1, "name": "%s", "seed": 1, "report": {"fit_fraction": %s}}\n' "$name" "$f" > "$report"
# summarise.py reads <case>/compare_f<f>.h5: one folder per closure, each against the ensemble.
"$granseg" calibrate "$@" --case "$report" -o "$dir/ensemble.json" > "$dir/ensemble_calibrate.txt" 2>&1
mkdir -p "$out/${name}_ensemble"
"$granseg" compare "$report" "$dir/ensemble.json" "$@" --steady -o "$out/${name}_ensemble/compare_f$f.h5" \
  > "$out/${name}_ensemble/compare_f$f.txt" 2>&1
k=0
for dem in "$@"; do
  k=$((k + 1))
  "$granseg" calibrate "$dem" --case "$report" -o "$dir/seed_$k.json" > "$dir/seed_${k}_calibrate.txt" 2>&1
  mkdir -p "$out/${name}_seed_$k"
  "$granseg" compare "$report" "$dir/seed_$k.json" "$@" --steady -o "$out/${name}_seed_$k/compare_f$f.h5" \
    > "$out/${name}_seed_$k/compare_f$f.txt" 2>&1
done
echo "$name: ensemble of $# and each seed alone, against the ensemble's steady profile: $out/${name}_*/compare_f$f.txt"
