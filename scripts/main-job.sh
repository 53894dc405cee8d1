#!/usr/bin/env bash
# The main job of pcl_pwclo, end to end on a fresh machine (after scripts/install-deps.sh):
#   1. build (Release);
#   2. generate a short synthetic sequence with moving cars and cyclists (pwclo_synth);
#   3. scan-to-scan odometry with the shipped PWCLO-Net model and PCL's ICP point-to-point,
#      point-to-plane, GICP and NDT (pwclo_odometry, same data, same machine);
#   4. the KITTI metric of every method beside the others, with plots (pwclo_eval), and the
#      time per frame pair.
# Usage: scripts/main-job.sh [work-dir (default ./work)] [frames (default 60)]
set -euo pipefail
cd "$(dirname "$0")/.."
work=${1:-work}
frames=${2:-60}
mkdir -p "$work"
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j "$(nproc)" --target pwclo_synth pwclo_odometry pwclo_eval

echo; echo "== 1. a synthetic urban sequence with moving objects ($frames frames)"
build/pwclo_synth --out "$work/data" --sequence 00 --frames "$frames" --preset urban --seed 301 --overwrite

methods="icp icp_plane gicp ndt"
model=models/pwclo_default.pwclo
if [ -f "$model" ]; then
  methods="pwclo $methods"
else
  echo "note: $model is missing (no shipped model in this checkout); PWCLO-Net is left out of the table"
fi
echo; echo "== 2. odometry: $methods"
results=()
for m in $methods; do
  # PCL's methods start each pair at the previous pair's motion; the shipped model (an early,
  # reduced one: docs/model-card.md) is steadier from the identity.
  guess=constant-velocity; [ "$m" = pwclo ] && guess=identity
  build/pwclo_odometry --method "$m" --dataset "$work/data" --sequence 00 --out "$work/results/$m" --guess "$guess" --quiet
  results+=(--result-dir "$work/results/$m")
done

echo; echo "== 3. KITTI metric (segments of 10..40 m: the sequence is short), time per pair"
build/pwclo_eval --gt-dir "$work/data" "${results[@]}" --sequences 00 --lengths 10,20,30,40 --step 5 --out "$work/eval"
echo
printf '%-10s %10s %10s %10s %10s %10s\n' method "median ms" "p90 ms" "p99 ms" "max ms" "peak MiB"
for m in $methods; do
  s="$work/results/$m/00_summary.txt"
  printf '%-10s %10s %10s %10s %10s %10s\n' "$m" "$(awk '/^ms_per_pair_median/{print $2}' "$s")" \
    "$(awk '/^ms_per_pair_p90/{print $2}' "$s")" "$(awk '/^ms_per_pair_p99/{print $2}' "$s")" \
    "$(awk '/^ms_per_pair_max/{print $2}' "$s")" "$(awk '/^peak_rss_mib/{print $2}' "$s")"
done
echo; echo "tables, CSV, JSON and plots (trajectories: traj_00.png) in $work/eval/"
