#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan + UBSan) and runs each one, bounded.
# Usage: scripts/fuzz.sh [seconds-per-target (default 60)] [build-dir (default build-fuzz)]
#        scripts/fuzz.sh --ci [build-dir]
# The first form explores at random for a time (on demand: the longer, the more it finds); new
# inputs accumulate in <build-dir>/corpus/<name>/. --ci (what scripts/test.sh runs) is the same
# search with a fixed amount of work: seed 1, a fixed number of executions per target (about 15 s
# each on a CI machine) from the seed corpus alone, so a loaded machine searches as far as an idle
# one (close to reproducible; libFuzzer reads the corpus in directory order).
# Seeds: fuzz/corpus/<target without fuzz_>/; crashes go to <build-dir>/crashes/ (and the script fails).
set -euo pipefail
cd "$(dirname "$0")/.."
ci=0 seconds=60
if [ "${1:-}" = --ci ]; then ci=1; else seconds=${1:-60}; fi
build=${2:-build-fuzz}  # the second argument in both forms
CC=clang CXX=clang++ cmake -S fuzz -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$build"
mkdir -p "$build/crashes"

# --ci: executions per target, ~15 s at the rates CI measured (stat::average_exec_per_sec).
ci_runs() {
  case "$1" in
    fuzz_scan_file | fuzz_cli_odometry) echo 35000 ;;
    fuzz_weights_header) echo 230000 ;;
    fuzz_poses_tum) echo 350000 ;;
    fuzz_velodyne_bin) echo 800000 ;;
    *) echo 450000 ;;
  esac
}

status=0
for exe in "$build"/fuzz_*; do
  # Only the executables (a second run finds the .log files of the first beside them).
  case "$exe" in *.log) continue ;; esac
  [ -f "$exe" ] && [ -x "$exe" ] || continue
  name=$(basename "$exe"); seed=fuzz/corpus/${name#fuzz_}; work="$build/corpus/${name#fuzz_}"
  if [ $ci = 1 ]; then
    work="$build/corpus-ci/${name#fuzz_}"; rm -rf "$work"
    runs=$(ci_runs "$name")
    bound=(-seed=1 -runs="$runs" -max_total_time=120)
    echo "== $name: $runs executions, seed 1 (seeds: $seed)"
  else
    bound=(-max_total_time="$seconds")
    echo "== $name: ${seconds} s (seeds: $seed)"
  fi
  mkdir -p "$work"
  if ! "$exe" "${bound[@]}" -max_len=65536 -rss_limit_mb=2048 -timeout=10 \
       -artifact_prefix="$build/crashes/${name}-" -print_final_stats=1 "$work" "$seed" 2>"$build/$name.log"; then
    echo "$name: FAILED (see $build/$name.log and $build/crashes/)"; status=1
    grep -E "ERROR|SUMMARY|Test unit written" "$build/$name.log" | head -5 || true
  fi
  grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|stat::new_units_added" "$build/$name.log" | tr '\n' ' ' || true; echo
done
exit $status
