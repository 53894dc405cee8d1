#!/usr/bin/env bash
# Reproduces the accuracy table of docs/model-card.md: held-out synthetic test sequences 07-10
# (seeds 201-204, never used in training), PWCLO-Net with a given model beside PCL's ICP
# point-to-point, point-to-plane, GICP and NDT, then pwclo_eval.
# Usage: scripts/model-card-eval.sh DATA_ROOT OUT_DIR MODEL [frames per sequence (default 120)] [methods]
set -euo pipefail
cd "$(dirname "$0")/.."
root=${1:?DATA_ROOT}; out=${2:?OUT_DIR}; model=${3:?MODEL}; frames=${4:-120}
methods=${5:-"pwclo icp icp_plane gicp ndt"}
gt=data/kitti_gt_poses
syn() { [ -d "$root/sequences/$1" ] || build/pwclo_synth --out "$root" --sequence "$1" --frames "$frames" --quiet "${@:2}"; }
syn 07 --preset urban --seed 201
syn 08 --preset country --seed 202
syn 09 --preset urban --trajectory $gt/09.txt --seed 203
syn 10 --preset highway --seed 204
dirs=()
for m in $methods; do
  for s in 07 08 09 10; do
    [ -f "$out/$m/$s.txt" ] || build/pwclo_odometry --method "$m" --dataset "$root" --sequence "$s" --out "$out/$m" \
      --guess constant-velocity --model "$model" --quiet
  done
  dirs+=(--result-dir "$out/$m")
done
build/pwclo_eval --gt-dir "$root" "${dirs[@]}" --sequences 07,08,09,10 --lengths 10,20,30,40,50,60,70,80 --out "$out/eval"
