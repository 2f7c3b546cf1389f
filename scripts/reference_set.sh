#!/usr/bin/env bash
# The reference set of a refactoring: runs one granseg binary over the main job's case (granseg run),
# the anchor continuum case (transient and steady), a sweep, calibrate and compare --steady on the
# run's DEM file, and the fitted closure's steady solve, into one folder. Two folders made by
# binaries before and after a refactor are held against each other by scripts/compare_reference.py
# (bit-identical datasets and closure values, provenance aside). Every path the outputs record is
# relative to the folder, so that two folders can be compared.
# Usage: scripts/reference_set.sh GRANSEG_BINARY OUTPUT_DIR [DEM_FILE]
#   DEM_FILE: skip granseg run and calibrate/compare this DEM output (a quick check of the
#   calibration and continuum layers); it is copied to OUTPUT_DIR/run/dem.h5.
set -euo pipefail
granseg=$(realpath "$1")
repo=$(realpath "$(dirname "$0")/..")
mkdir -p "$2/cases" "$2/run"
out=$(realpath "$2")
cp "$repo/cases/main.json" "$repo/cases/continuum/anchor.json" "$repo/cases/continuum/anchor_steady.json" "$out/cases/"
cd "$out"
if [[ -n "${3:-}" ]]; then
  cp "$3" run/dem.h5
else
  "$granseg" run cases/main.json -o run --threads 2 > run.log 2>&1
fi
"$granseg" solve cases/anchor.json -o anchor.h5 > anchor.log 2>&1
"$granseg" solve cases/anchor_steady.json -o anchor_steady.h5 > /dev/null 2>&1
"$granseg" sweep cases/anchor.json --set /continuum/segregation/0/S=0.05:0.2:4 \
  --set /continuum/diffusion/A=log:1e-3:1e-1:3 --profiles --threads 2 -o sweep.h5 > /dev/null 2>&1
"$granseg" calibrate run/dem.h5 -o closure.json > calibrate.log 2>&1
"$granseg" compare cases/main.json closure.json run/dem.h5 --steady -o comparison.h5 > compare.log 2>&1
# The fitted closure's steady profile, on a case that leaves the closure to the file.
cat > cases/closure_check.json <<'CASE'
{"schema": 1, "name": "closure_check", "seed": 1,
 "continuum": {"grid": {"kind": "uniform", "cells": 80}, "mode": "steady"}}
CASE
"$granseg" solve cases/closure_check.json --closure closure.json -o closure_steady.h5 > /dev/null 2>&1
echo "reference set in $out"
