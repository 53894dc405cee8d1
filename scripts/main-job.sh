#!/usr/bin/env bash
# The main job of pcl_pwclo, end to end: build, then run the furthest pipeline that exists.
# Usage: scripts/main-job.sh [work-dir]   (default: ./work, git-ignored)
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-work}
mkdir -p "$work"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPWCLO_BUILD_TESTS=OFF >/dev/null
cmake --build build -j "$(nproc)"

echo
echo "== KITTI ground truth shipped in data/ (the trajectories the generator can drive along)"
build/pwclo_poses data/kitti_gt_poses/*.txt
build/pwclo_poses data/kitti_gt_poses/04.txt --out "$work/04_lidar.tum" --format tum --to-lidar

echo
echo "Still to come in this pipeline (see the open issues): pwclo_synth (a generated sequence with"
echo "moving objects), pwclo_odometry with the shipped PWCLO-Net model and PCL's ICP/GICP/NDT, and"
echo "pwclo_eval's KITTI metric table."
