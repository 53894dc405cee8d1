#!/usr/bin/env bash
# ThreadSanitizer build of the torch-free parts (pwclo_base, as scripts/sanitize-fast.sh) and
# their threaded tests, each run directly: the geometric registration's threads (fixed chunks
# summed in order), the generator's writer pool and the registration's model cache (one model per
# file shared between threads: util/shared_cache.h). scripts/test.sh runs it in CI.
# libtorch and PCL are not TSan-instrumented (libtorch's OpenMP/OpenBLAS workers synchronise
# outside TSan's view, and PCL's io library loads OpenNI2, reported at start-up:
# scripts/tsan.supp), so the rest of the torch-side concurrency (test/pcl/test_registration_concurrent,
# a TSan build of about an hour) is left to the manual run in docs/robustness.md.
# Measured: build 186 s on one core (a fresh build-tsan-base), tests 9 s; a race put into the
# registration's chunks (two threads summing into one) is reported and fails the step.
# Usage: scripts/tsan-fast.sh [build-dir (default build-tsan-base)]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/lib/sanitized-base.sh
build=${1:-build-tsan-base}
start=$(date +%s)
# test binary: the tests that run threads (the rest of test/base is single-threaded; ASan covers it)
declare -A filters=(
  [test_geometric_alignment]='GeometricAlignment.Threads*'
  [test_synth_sequence]='SynthSequence.SameSeedGivesIdenticalBytesOnAnyThreadCount*'
  [test_shared_cache]='SharedCache.*'
)
targets=("${!filters[@]}")
pwclo_sanitized_base_build "$build" thread "${targets[@]}"
built=$(date +%s)
export TSAN_OPTIONS=${TSAN_OPTIONS:-halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/tsan.supp}
status=0
for name in "${targets[@]}"; do
  pwclo_sanitized_base_test "$build" "$name" "${filters[$name]}" || status=1
done
echo "tsan-fast: build $((built - start)) s, tests $(( $(date +%s) - built )) s"
exit $status
