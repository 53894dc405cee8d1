#!/usr/bin/env bash
# Configures, builds (Release) and runs every test suite. Usage: scripts/test.sh [build-dir]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
jobs=$(nproc)
# Every document the code and docs cite is in the repository (docs/, analysis/reference/).
scripts/check-doc-citations.sh
# No room (folder) of the library includes one that includes it back (docs/where-things-are.md).
scripts/check-rooms.py
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPWCLO_BUILD_TESTS=ON -DPWCLO_BUILD_EXAMPLES=ON -DPWCLO_WITH_PCL=ON
cmake --build "$build" -j "$jobs"
ctest --test-dir "$build" -j "$jobs" --output-on-failure --timeout 1200
# The Python module (python/, docs/python.md) and its examples under pytest (test/python), with the
# interpreter the module was built for (no __pycache__ left in the tree); skipped, and said so, where
# it was not built.
if [ -f "$build/python/interpreter.txt" ] && [ -d "$build/python/pcl_pwclo" ]; then
  build_abs=$(cd "$build" && pwd)
  PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$build_abs/python" PWCLO_BUILD_DIR="$build_abs" \
    "$(cat "$build/python/interpreter.txt")" -m pytest -q -p no:cacheprovider test/python
else
  echo "test.sh: the Python module was not built (python3-dev, pybind11-dev: scripts/install-deps.sh): no pytest"
fi
# The parsers of outside input under libFuzzer with ASan + UBSan, bounded and reproducible
# (scripts/fuzz.sh --ci: seed 1, fixed executions); PWCLO_FUZZ_SECONDS=N explores at random instead.
if [ "${PWCLO_SKIP_FUZZ:-0}" != 1 ]; then
  if [ -n "${PWCLO_FUZZ_SECONDS:-}" ]; then scripts/fuzz.sh "$PWCLO_FUZZ_SECONDS"; else scripts/fuzz.sh --ci; fi
fi
# The torch-free parts under ASan + UBSan with their tests (scripts/sanitize-fast.sh).
if [ "${PWCLO_SKIP_SANITIZE:-0}" != 1 ]; then
  scripts/sanitize-fast.sh
fi
# The torch-free threaded code under ThreadSanitizer (scripts/tsan-fast.sh: the geometric
# registration's threads, the generator's writer pool). libtorch is not TSan-instrumented, so the
# registration's concurrency tests (test_registration_concurrent) run in the suite above only.
if [ "${PWCLO_SKIP_TSAN:-0}" != 1 ]; then
  scripts/tsan-fast.sh
fi
