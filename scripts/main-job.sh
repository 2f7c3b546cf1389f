#!/usr/bin/env bash
# The main job: installs what is missing, builds granseg, and runs the default case end to end.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)" --target granseg
mkdir -p out
./build/granseg run cases/default.json -o out/default
