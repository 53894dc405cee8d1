#!/usr/bin/env bash
# ASan + UBSan build of the parts that build fast (pwclo_base: the parsers, geometry, metric,
# preprocessing, synthetic data; no torch, no PCL) and their test suites (test/base), each run
# directly. scripts/test.sh runs it in CI; the whole suite under ASan: docs/robustness.md.
# Usage: scripts/sanitize-fast.sh [build-dir (default build-asan-base)]
# test_pwclo_eval and test_synth_sequence run the tools, which link libtorch: left to the full run.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/sanitized-base.sh
build=${1:-build-asan-base}
start=$(date +%s)
targets=()
for src in test/base/test_*.cpp; do
  name=$(basename "$src" .cpp)
  case "$name" in test_pwclo_eval|test_synth_sequence) continue ;; esac
  targets+=("$name")
done
pwclo_sanitized_base_build "$build" address "${targets[@]}"
built=$(date +%s)
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:strict_string_checks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
status=0
for name in "${targets[@]}"; do
  pwclo_sanitized_base_test "$build" "$name" || status=1
done
echo "sanitize-fast: build $((built - start)) s, tests $(( $(date +%s) - built )) s"
exit $status
