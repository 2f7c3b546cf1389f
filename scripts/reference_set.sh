#!/usr/bin/env bash
# The reference set of a refactoring: runs one granseg binary over the main job's case (granseg run),
# the anchor continuum case (transient and steady), a sweep, and calibrate/compare on the run's DEM
# file, into one folder. Two folders made by binaries before and after a refactor are held against
# each other by scripts/compare_reference.py (bit-identical datasets and closure values, provenance
# aside).
# Usage: scripts/reference_set.sh GRANSEG_BINARY OUTPUT_DIR [DEM_FILE]
#   DEM_FILE: reuse this run's DEM output for calibrate/compare instead of the one granseg run made.
set -euo pipefail
granseg=$(realpath "$1"); out=$2
cd "$(dirname "$0")/.."
mkdir -p "$out"
"$granseg" run cases/main.json -o "$out/run" --threads 2 > "$out/run.log" 2>&1
"$granseg" solve cases/continuum/anchor.json -o "$out/anchor.h5" > "$out/anchor.log" 2>&1
"$granseg" solve cases/continuum/anchor_steady.json -o "$out/anchor_steady.h5" > /dev/null 2>&1
"$granseg" sweep cases/continuum/anchor.json --set /continuum/segregation/0/S=0.05:0.2:4 \
  --set /continuum/diffusion/A=log:1e-3:1e-1:3 --profiles --threads 2 -o "$out/sweep.h5" > /dev/null 2>&1
dem=${3:-$(ls "$out"/run/dem*.h5 | head -1)}
"$granseg" calibrate "$dem" -o "$out/closure.json" > "$out/calibrate.log" 2>&1
"$granseg" compare cases/main.json "$out/closure.json" "$dem" --steady -o "$out/comparison.h5" \
  > "$out/compare.log" 2>&1
# The fitted closure's steady profile and its transient, on a case that leaves the closure to the file.
cat > "$out/closure_case.json" <<'CASE'
{"schema": 1, "name": "closure_check", "seed": 1,
 "continuum": {"grid": {"kind": "uniform", "cells": 80}, "mode": "steady"}}
CASE
"$granseg" solve "$out/closure_case.json" --closure "$out/closure.json" -o "$out/closure_steady.h5" > /dev/null 2>&1
echo "reference set in $out"
