#!/usr/bin/env bash
# Fails, listing the files, when a tracked C++ file differs from .clang-format (Debian 12's
# clang-format 14). Fix with: clang-format -i $(git ls-files '*.cpp' '*.hpp')
set -euo pipefail
cd "$(dirname "$0")/.."
bad=()
while IFS= read -r f; do
  clang-format --style=file --dry-run --Werror "$f" > /dev/null 2>&1 || bad+=("$f")
done < <(git ls-files '*.cpp' '*.hpp')
if ((${#bad[@]})); then
  echo "check_format: ${#bad[@]} files differ from .clang-format: ${bad[*]}" >&2
  echo "check_format: fix with clang-format -i ${bad[*]}" >&2
  exit 1
fi
echo "check_format: $(git ls-files '*.cpp' '*.hpp' | wc -l) files match .clang-format"
