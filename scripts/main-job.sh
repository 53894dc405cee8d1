#!/usr/bin/env bash
# The main job of pcl_pwclo, end to end on a fresh machine (after scripts/install-deps.sh):
#   1. build (Release);
#   2. generate a short synthetic urban sequence with moving cars and cyclists along a turning
#      stretch of the real KITTI 07 path (frames 230-349 by default: 66 m, a 119 degree turn);
#   3. scan-to-scan odometry with the shipped PWCLO-Net model (alone, with pitch, roll and height
#      from the road planes: --ground-alignment, with that and the mirror-averaged rotation:
#      --mirror-average-rotation, and with the GICP refinement after it: --refine gicp) and PCL's
#      ICP point-to-point, point-to-plane, GICP and NDT with
#      their tuned parameter sets (pwclo_odometry, same data, same machine);
#   4. the KITTI metric of every method beside the others with the time per frame pair, and plots
#      (pwclo_eval, through scripts/benchmark.sh: the same comparison on a short sequence).
# Usage: scripts/main-job.sh [work-dir (default ./work)] [frames (default 120)] [PCL parameter sets:
#        tuned (default), shared, or tuned,shared for both (docs/benchmarks.md, "Tuned baselines")]
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib/benchmark-common.sh
source scripts/lib/benchmark-common.sh
case ${1:-} in -h | --help) pwclo_print_header "$0"; exit 0 ;; esac
work=${1:-work}
frames=${2:-120}
baseline_params=${3:-tuned}
[[ $frames =~ ^[0-9]+$ && $frames -ge 2 ]] || pwclo_die "frames '$frames': give a whole number of frames, at least 2"
build=${PWCLO_BUILD_DIR:-build}
mkdir -p "$work"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$(nproc)" --target pwclo_synth pwclo_odometry pwclo_eval

echo; echo "== 1. a synthetic urban sequence with moving objects ($frames frames along KITTI 07 from frame 230)"
# KITTI 07 is used by no training sequence (docs/model-card.md); seed 301 by none either.
"$build/pwclo_synth" --out "$work/data" --sequence 00 --frames "$frames" --preset urban --seed 301 \
  --trajectory data/kitti_gt_poses/07.txt --trajectory-start 230 --overwrite

methods=$(pwclo_method_names "$build" pcl)  # icp,icp_plane,gicp,ndt
model=models/pwclo_default.pwclo
if [ -f "$model" ]; then
  methods=pwclo,$methods
else
  echo "note: $model is missing (no shipped model in this checkout); PWCLO-Net is left out of the table"
fi
echo; echo "== 2. odometry ($methods) and 3. the KITTI metric (segments of 10..50 m: the sequence is short)"
# PCL's methods start each pair at the previous pair's motion; the shipped model (a reduced one:
# docs/model-card.md) is steadier from the identity. One libtorch thread: at N = 2048 more are no
# faster (docs/benchmarks.md). --refine none,ground,ground-mirror,gicp: the network alone, with the
# ground alignment (pitch, roll and height from the road), with that and the mirror-averaged
# rotation (an option, docs/model-card.md, "Mirror-averaged rotation") and with the GICP refinement.
# --force: the data is new.
PWCLO_BUILD_DIR=$build scripts/benchmark.sh --data "$work/data" --sequences 00 --out "$work" --methods "$methods" \
  --model "$model" --threads 1 --guesses identity --refine none,ground,ground-mirror,gicp --baseline-params "$baseline_params" \
  --lengths 10,20,30,40,50 --step 5 --force
