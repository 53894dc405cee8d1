#!/usr/bin/env bash
# Applies the project's one C++ style (.clang-format) to every C++ file git tracks, or with
# --check lists the files that differ from it and exits 1 when any does.
# Usage: scripts/format.sh [--check]
set -euo pipefail
cd "$(dirname "$0")/.."
command -v clang-format >/dev/null || { echo "format.sh: clang-format is not installed (apt-get install clang-format)" >&2; exit 2; }
mapfile -t files < <(git ls-files '*.cpp' '*.h' '*.hpp')
if [ "${1:-}" = --check ]; then
  bad=0
  for f in "${files[@]}"; do
    if ! clang-format "$f" | cmp -s - "$f"; then echo "$f"; bad=1; fi
  done
  [ "$bad" = 0 ] && echo "format.sh: all ${#files[@]} files follow .clang-format"
  exit $bad
fi
[ $# -eq 0 ] || { echo "usage: $0 [--check]" >&2; exit 2; }
clang-format -i "${files[@]}"
echo "format.sh: formatted ${#files[@]} files"
