#!/usr/bin/env bash
# Installs the build tree into a temporary (non-system) prefix, then configures and builds the
# downstream project (every installed header compiled alone) and runs the installed pwclo_synth and
# the downstream program WITHOUT LD_LIBRARY_PATH: the installed libraries and tools must find each
# other by their RUNPATH. Usage: run.sh BUILD_DIR
set -euo pipefail
build=$1; src=$(cd "$(dirname "$0")" && pwd); work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" >/dev/null
cmake -S "$src" -B "$work/build" -DCMAKE_PREFIX_PATH="$work/prefix" -DCMAKE_BUILD_TYPE=Release \
  -DPWCLO_INCLUDE_ROOT="$work/prefix/include" >/dev/null
cmake --build "$work/build" -j "$(nproc)" >/dev/null
unset LD_LIBRARY_PATH
"$work/prefix/bin/pwclo_synth" --out "$work/synth" --frames 2 --preset urban --seed 11 --quiet >/dev/null
"$work/build/downstream" "$work/prefix/share/pcl_pwclo/models/pwclo_default.pwclo" "$work/synth"
