#!/usr/bin/env bash
# Where learning wins, measured (docs/benchmarks.md, "Where learning wins"):
# every method (PCL's four with their tuned parameter sets, PWCLO-Net alone, with the ground
# alignment, with the mirror-averaged rotation on top and with --refine gicp), the identity guess
# for all, on held-out synthetic sequences, in three regimes:
#   full   every scan (10 Hz)                       - (c) no initial guess at all
#   5hz    every 2nd scan, 3.3hz every 3rd scan     - (a) lower frame rates
#   crowd  --traffic-scale 3 (three times the moving traffic per km) - (b) crowded scenes
# and the check against every tuned PCL method (urban seed 801 and highway seed 802, 100 frames).
# Each table is one scripts/benchmark.sh run. Run with --help for the options.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib/benchmark-common.sh
source scripts/lib/benchmark-common.sh

usage() {
  cat <<EOF
Usage: scripts/learning-regimes.sh [OPTIONS] [TABLE...]

TABLE is any of full, 5hz, 3.3hz, crowd, done-when (default all, in this order). Data (seeds
851-854 and 801-802: used by no other sequence of the project; urban and highway, moving
objects):
  WORK/regimes/data   00 urban seed 851, 01 highway seed 852 (--frames each);
                      02 urban seed 853, 03 highway seed 854 with --traffic-scale 3
  WORK/done/data      00 urban seed 801, 01 highway seed 802 (100 frames each)
Every table: rows icp, icp_plane, gicp, ndt (tuned sets, 1 thread), pwclo-id-t1,
pwclo-id-t1-ground (pitch, roll and height from the road), pwclo-id-t1-ground-mirror (that and
the mirror-averaged rotation) and pwclo-id-t1-gicp (the shipped model, 1 thread), all from the
identity guess; segments of 10, 20, 30 m every 5 frames (the sequences are short: not KITTI's
100..800 m).

Options:
  --work DIR       work folder (default work); tables in DIR/regimes/TABLE/eval/table.md and
                   DIR/done/eval/table.md
  --frames N       frames of the sequences 851-854 (default 60)
  --methods LIST   passed to scripts/benchmark.sh (default pwclo,icp,icp_plane,gicp,ndt)
  -h, --help       this text

Environment: PWCLO_BUILD_DIR (default build) holds the tools.
EOF
}

build=${PWCLO_BUILD_DIR:-build}
work=work frames=60 methods=pwclo,icp,icp_plane,gicp,ndt tables=()
while [ $# -gt 0 ]; do
  case $1 in
    -h | --help) usage; exit 0 ;;
    --work | --frames | --methods)
      if [ $# -lt 2 ] || [ -z "$2" ]; then pwclo_die "$1 needs a value (see --help)"; fi
      case $1 in --work) work=$2 ;; --frames) frames=$2 ;; --methods) methods=$2 ;; esac
      shift 2 ;;
    full | 5hz | 3.3hz | crowd | done-when) tables+=("$1"); shift ;;
    *) pwclo_die "unknown argument '$1'; give tables among full, 5hz, 3.3hz, crowd, done-when (see --help)" ;;
  esac
done
[[ $frames =~ ^[0-9]+$ && $frames -ge 10 ]] || pwclo_die "--frames '$frames': give a whole number of frames, at least 10"
[ ${#tables[@]} -gt 0 ] || tables=(full 5hz 3.3hz crowd done-when)
pwclo_require_tools "$build" pwclo_synth pwclo_odometry pwclo_eval

# gen ROOT SEQUENCE FRAMES ARGS...: a sequence, unless it is there.
gen() {
  local root=$1 s=$2 n=$3
  shift 3
  [ -d "$root/sequences/$s/velodyne" ] && return 0
  "$build/pwclo_synth" --out "$root" --sequence "$s" --frames "$n" --threads 1 --quiet "$@"
}
refines=none,ground,ground-mirror,gicp lengths=10,20,30
common=(--methods "$methods" --threads 1 --guesses identity --pcl-guess identity --refine "$refines"
  --baseline-params tuned --lengths "$lengths" --step 5)
for t in "${tables[@]}"; do
  echo; echo "== table $t"
  case $t in
    full | 5hz | 3.3hz)
      gen "$work/regimes/data" 00 "$frames" --preset urban --seed 851
      gen "$work/regimes/data" 01 "$frames" --preset highway --seed 852
      stride=1 && [ "$t" = 5hz ] && stride=2
      [ "$t" = 3.3hz ] && stride=3
      PWCLO_BUILD_DIR=$build scripts/benchmark.sh --data "$work/regimes/data" --sequences 00,01 \
        --out "$work/regimes/$t" --stride "$stride" "${common[@]}" ;;
    crowd)
      gen "$work/regimes/data" 02 "$frames" --preset urban --seed 853 --traffic-scale 3
      gen "$work/regimes/data" 03 "$frames" --preset highway --seed 854 --traffic-scale 3
      PWCLO_BUILD_DIR=$build scripts/benchmark.sh --data "$work/regimes/data" --sequences 02,03 \
        --out "$work/regimes/$t" "${common[@]}" ;;
    done-when)
      gen "$work/done/data" 00 100 --preset urban --seed 801
      gen "$work/done/data" 01 100 --preset highway --seed 802
      PWCLO_BUILD_DIR=$build scripts/benchmark.sh --data "$work/done/data" --sequences 00,01 \
        --out "$work/done" "${common[@]}" ;;
  esac
done
