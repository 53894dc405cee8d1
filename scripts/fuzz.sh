#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each for a bounded time.
# Usage: scripts/fuzz.sh [seconds-per-target (default 60)] [build-dir (default build-fuzz)]
# Seeds: fuzz/corpus/<target without fuzz_>/; new inputs go to <build-dir>/corpus/<name>/;
# crashes to <build-dir>/crashes/ (and the script fails).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=${2:-build-fuzz}
CC=clang CXX=clang++ cmake -S fuzz -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build"
mkdir -p "$build/crashes"
status=0
for exe in "$build"/fuzz_*; do
  # Only the executables (a second run finds the .log files of the first beside them).
  case "$exe" in *.log) continue ;; esac
  [ -f "$exe" ] && [ -x "$exe" ] || continue
  name=$(basename "$exe"); seed=fuzz/corpus/${name#fuzz_}; work="$build/corpus/${name#fuzz_}"
  mkdir -p "$work"
  echo "== $name: ${seconds} s (seeds: $seed)"
  if ! "$exe" -max_total_time="$seconds" -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
       -artifact_prefix="$build/crashes/${name}-" -print_final_stats=1 "$work" "$seed" 2>"$build/$name.log"; then
    echo "$name: FAILED (see $build/$name.log and $build/crashes/)"; status=1
  fi
  grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added" "$build/$name.log" | tr '\n' ' ' || true; echo
done
exit $status
