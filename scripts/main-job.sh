#!/usr/bin/env bash
# The main job: installs what is missing, builds granseg, and runs cases/main.json end to end: the
# shallow bed of the seed cell sheared until it is steady, calibrated on the start of the run, its
# steady profile predicted and compared (report: out/main/report.md).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target granseg
mkdir -p out
./build/granseg run cases/main.json -o out/main
