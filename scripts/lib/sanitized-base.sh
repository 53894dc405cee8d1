# The torch-free parts (pwclo_base) built under a sanitizer and their test binaries run one by one:
# what scripts/sanitize-fast.sh (ASan + UBSan) and scripts/tsan-fast.sh (ThreadSanitizer) share.
# Sourced by them, from the repository root.

# pwclo_sanitized_base_build BUILD SANITIZER TARGET...: configures BUILD with
# -DPWCLO_SANITIZE=SANITIZER (no PCL, examples, benchmarks or precompiled headers), builds TARGETs.
pwclo_sanitized_base_build() {
  local build=$1 sanitizer=$2
  shift 2
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPWCLO_SANITIZE="$sanitizer" -DPWCLO_WITH_PCL=OFF \
    -DPWCLO_BUILD_EXAMPLES=OFF -DPWCLO_BUILD_BENCHMARKS=OFF -DPWCLO_USE_PCH=OFF >/dev/null
  cmake --build "$build" -j "$(nproc)" --target "$@"
}

# pwclo_sanitized_base_test BUILD NAME [FILTER]: runs BUILD/test/NAME (only the tests of the gtest
# FILTER when given: then a run of no test fails too), its output in BUILD/NAME.log; prints passed,
# or FAILED with the log's last lines, and returns 1.
pwclo_sanitized_base_test() {
  local build=$1 name=$2 filter=${3:-}
  local args=(--gtest_brief=1) label=$name
  if [ -n "$filter" ]; then
    args+=(--gtest_filter="$filter")
    label="$name ($filter)"
  fi
  if "$build/test/$name" "${args[@]}" > "$build/$name.log" 2>&1 &&
    { [ -z "$filter" ] || grep -Eq '^\[  PASSED  \] [1-9]' "$build/$name.log"; }; then
    echo "$label: passed"
  else
    echo "$name: FAILED (see $build/$name.log)"
    tail -30 "$build/$name.log"
    return 1
  fi
}
