#!/usr/bin/env bash
# Installs what is missing, checks that the C++ sources match .clang-format, builds granseg
# (Release) and runs every test with CTest on 2 cores;
# then builds the tree again with AddressSanitizer and UndefinedBehaviorSanitizer (build-asan/)
# and runs the whole suite under them (scripts/sanitize.sh; any sanitizer report fails).
# GRANSEG_SANITIZE=0 skips the sanitizer pass.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --with-tests
scripts/check_format.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 600
if [[ "${GRANSEG_SANITIZE:-1}" != 0 ]]; then
  scripts/sanitize.sh address
fi
