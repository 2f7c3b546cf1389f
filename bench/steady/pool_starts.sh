#!/usr/bin/env bash
# Pooled starts against one law per start, on DEM runs that reached steady state from both
# starts. For every mixture (a folder holding dem.h5 of its mixed start; the inverse start is the
# same path with _mixed -> _inverse) and every fit fraction f:
#   own/<case>/     granseg calibrate <case>/dem.h5 on its first f, compare --steady (as run_ladder.sh)
#   pooled/<case>/  granseg calibrate MIXED INVERSE --pool-starts on both starts' first f (one law for
#                   the mixture), compare --steady against each start's DEM
# Both with the same binary, so that the two tables differ by the pooling alone. Then
#   /usr/bin/python3 bench/steady/summarise.py OUT/own --markdown OUT/own.md   (and pooled)
#   /usr/bin/python3 bench/steady/before_after.py --before OUT/own.md --after OUT/pooled.md
# Each pooled closure's verdict (do the starts agree on one law?) goes to OUT/verdicts.txt.
#
# Usage: bash bench/steady/pool_starts.sh BUILD OUT MIXED_FOLDER [MIXED_FOLDER ...]
#   FRACTIONS  default "0.05 0.1 0.2"
set -euo pipefail
build=${1:?usage: pool_starts.sh BUILD OUT MIXED_FOLDER ...}
out=${2:?usage: pool_starts.sh BUILD OUT MIXED_FOLDER ...}
shift 2
(($# > 0)) || { echo "pool_starts.sh: no mixture folder given" >&2; exit 2; }
granseg=$(cd "$build" && pwd)/granseg
fractions=${FRACTIONS:-"0.05 0.1 0.2"}
mkdir -p "$out/own" "$out/pooled"
: > "$out/verdicts.txt"
now() { date +%s.%N; }
seconds() { echo "$2 - $1" | bc; }
dem_seconds() { grep -h '^dem_seconds' "$1/times.txt" 2>/dev/null || true; }
for mixed in "$@"; do
  mixed=${mixed%/}
  inverse=${mixed%_mixed}_inverse
  [[ "$mixed" == *_mixed && -f "$mixed/dem.h5" && -f "$inverse/dem.h5" ]] ||
    { echo "pool_starts.sh: $mixed: need <name>_mixed/dem.h5 and <name>_inverse/dem.h5" >&2; exit 2; }
  mixture=$(basename "${mixed%_mixed}")
  for start in "$mixed" "$inverse"; do
    for kind in own pooled; do
      mkdir -p "$out/$kind/$(basename "$start")"
      dem_seconds "$start" > "$out/$kind/$(basename "$start")/times.txt"
    done
  done
  for f in $fractions; do
    report="$out/pooled/report_${mixture}_f$f.json"
    printf '{"schema": 1, "name": "%s_f%s", "seed": 1, "report": {"fit_fraction": %s}}\n' "$mixture" "$f" "$f" > "$report"
    for start in "$mixed" "$inverse"; do
      dir="$out/own/$(basename "$start")"
      t0=$(now)
      "$granseg" calibrate "$start/dem.h5" --case "$report" -o "$dir/closure_f$f.json" > "$dir/calibrate_f$f.txt" 2>&1
      t1=$(now)
      "$granseg" compare "$report" "$dir/closure_f$f.json" "$start/dem.h5" --steady -o "$dir/compare_f$f.h5" \
        > "$dir/compare_f$f.txt" 2>&1
      t2=$(now)
      echo "calibrate_seconds_f$f $(seconds "$t0" "$t1")" >> "$dir/times.txt"
      echo "compare_seconds_f$f $(seconds "$t1" "$t2")" >> "$dir/times.txt"
    done
    closure="$out/pooled/${mixture}_closure_f$f.json"
    t0=$(now)
    if ! "$granseg" calibrate "$mixed/dem.h5" "$inverse/dem.h5" --pool-starts --case "$report" -o "$closure" \
      > "$out/pooled/${mixture}_calibrate_f$f.txt" 2>&1; then
      echo "$mixture f=$f: pooling failed: $(tail -1 "$out/pooled/${mixture}_calibrate_f$f.txt")" | tee -a "$out/verdicts.txt"
      continue
    fi
    t1=$(now)
    echo "$mixture f=$f: $(tail -1 "$out/pooled/${mixture}_calibrate_f$f.txt" | sed 's/^ *//')" | tee -a "$out/verdicts.txt"
    for start in "$mixed" "$inverse"; do
      dir="$out/pooled/$(basename "$start")"
      t2=$(now)
      "$granseg" compare "$report" "$closure" "$start/dem.h5" --steady -o "$dir/compare_f$f.h5" > "$dir/compare_f$f.txt" 2>&1
      t3=$(now)
      # The pooled chain needs both starts' first f: its calibration is charged to each start.
      echo "calibrate_seconds_f$f $(seconds "$t0" "$t1")" >> "$dir/times.txt"
      echo "compare_seconds_f$f $(seconds "$t2" "$t3")" >> "$dir/times.txt"
    done
  done
done
