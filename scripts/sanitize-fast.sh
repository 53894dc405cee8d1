#!/usr/bin/env bash
# ASan + UBSan build of the parts that build fast (pwclo_base: the parsers, geometry, metric,
# preprocessing, synthetic data; no torch, no PCL) and their test suites (test/core), each run
# directly. scripts/test.sh runs it in CI; the whole suite under ASan: docs/robustness.md.
# Usage: scripts/sanitize-fast.sh [build-dir (default build-asan-core)]
# test_pwclo_eval and test_synth_sequence run the tools, which link libtorch: left to the full run.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-asan-core}
start=$(date +%s)
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPWCLO_SANITIZE=address -DPWCLO_WITH_PCL=OFF \
  -DPWCLO_BUILD_EXAMPLES=OFF -DPWCLO_BUILD_BENCHMARKS=OFF -DPWCLO_USE_PCH=OFF >/dev/null
targets=()
for src in test/core/test_*.cpp; do
  name=$(basename "$src" .cpp)
  case "$name" in test_pwclo_eval|test_synth_sequence) continue ;; esac
  targets+=("$name")
done
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"
built=$(date +%s)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
for name in "${targets[@]}"; do
  if "$build/test/$name" --gtest_brief=1 > "$build/$name.log" 2>&1; then
    echo "$name: passed"
  else
    echo "$name: FAILED (see $build/$name.log)"; tail -20 "$build/$name.log"; status=1
  fi
done
echo "sanitize-fast: build $((built - start)) s, tests $(( $(date +%s) - built )) s"
exit $status
