#!/usr/bin/env bash
# Checks every C++ source against the committed .clang-format; lists the files that differ.
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "check_format: clang-format not installed (scripts/setup.sh)"; exit 1; }
bad=0
while IFS= read -r f; do
  if ! clang-format --dry-run -Werror "$f" >/dev/null 2>&1; then
    echo "check_format: not formatted: $f"
    bad=1
  fi
done < <(git ls-files '*.cc' '*.h' 2>/dev/null || find dem fem coupling validation tests benchmarks -name '*.cc' -o -name '*.h')
if [[ $bad -ne 0 ]]; then echo "check_format: run clang-format -i on the files above"; exit 1; fi
echo "check_format: all sources formatted"
