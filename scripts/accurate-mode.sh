#!/usr/bin/env bash
# The accurate mode's comparison: the default registration (network + this project's mask-weighted
# GICP from two starts; its voxelised GICP beside it) against the network alone, the network with PCL's GICP as the
# refinement, and PCL's tuned GICP, point-to-plane ICP and NDT, on new synthetic sequences
# (urban, country, highway; validation seeds 1201-1203 for choices, held-out seeds 1301-1303) and,
# where PWCLO_REAL_DATA names a KITTI-layout root of real scans, on them (measured only: never trained or tuned on).
# Usage: scripts/accurate-mode.sh [--split validation|test|real|all] [--frames N] [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
split=all frames=100 out=work/accurate
while [ $# -gt 0 ]; do
  case "$1" in
    --split) split=$2; shift 2 ;;
    --frames) frames=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "accurate-mode.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
  esac
done
build=${PWCLO_BUILD_DIR:-build}
real=${PWCLO_REAL_DATA:-}  # a KITTI-layout folder of real scans with reference poses (measured only)
for tool in pwclo_synth pwclo_odometry pwclo_eval; do
  [ -x "$build/$tool" ] || { echo "accurate-mode.sh: $build/$tool missing: build first (scripts/test.sh)" >&2; exit 1; }
done
# Rows: name and pwclo_odometry options. 'today' is the refinement this project had before its own:
# PCL's GICP from the network's estimate alone, 50 iterations a pass.
rows=(
  "default|--method pwclo"
  "map|--method pwclo --map"
  "vgicp|--method pwclo --refine vgicp"
  "network|--method pwclo --refine none"
  "network-ground|--method pwclo --refine none --ground-alignment"
  "pcl-refine-ground|--method pwclo --ground-alignment --refine pcl-gicp --refine-iterations 50 --refine-max-correspondence 0.5 --refine-starts network --guess identity"
  "gicp|--method gicp"
  "icp_plane|--method icp_plane"
  "ndt|--method ndt"
)
run_rows() {  # DATA SEQUENCES LABEL [extra options]
  local data=$1 seqs=$2 label=$3; shift 3
  local dirs=()
  for row in "${rows[@]}"; do
    local name=${row%%|*} opts=${row#*|}
    for s in ${seqs//,/ }; do
      local dir="$out/$label/results/$name"
      [ -f "$dir/${s}_summary.txt" ] && continue
      # shellcheck disable=SC2086
      "$build/pwclo_odometry" $opts --threads 1 --dataset "$data" --sequence "$s" --out "$dir" --quiet "$@"
      echo "$label $name $s: $(grep -m1 'median' "$dir/${s}_summary.txt" || true)"
    done
    dirs+=(--result-dir "$out/$label/results/$name")
  done
  echo "${dirs[@]}"
}
synthetic() {  # LABEL FIRST_SEED
  local label=$1 seed=$2 data="$out/$1/data"
  local presets=(urban country highway)
  for k in 0 1 2; do
    local s; s=$(printf '%02d' $((k + 1)))
    [ -f "$data/poses/$s.txt" ] || "$build/pwclo_synth" --out "$data" --sequence "$s" --preset "${presets[$k]}" \
      --seed $((seed + k)) --frames "$frames" --quiet --overwrite
  done
  local dirs; dirs=$(run_rows "$data" 01,02,03 "$label" | tail -1)
  # shellcheck disable=SC2086
  "$build/pwclo_eval" --gt-dir "$data" --sequences 01,02,03 $dirs --lengths 10,20,30,40,50,60,70,80 \
    --out "$out/$label/eval" --no-plots > "$out/$label/eval.txt"
  cat "$out/$label/eval/table.txt" 2>/dev/null || cat "$out/$label/eval.txt"
}
case "$split" in validation|all) synthetic validation 1201 ;; esac
case "$split" in test|all) synthetic test 1301 ;; esac
case "$split" in
  real|all)
    if [ -z "$real" ] || [ ! -d "$real/sequences" ]; then
      echo "accurate-mode.sh: no real sets (set PWCLO_REAL_DATA to their KITTI-layout root): skipped"
    else
      for s in 00 01 02; do
        run_rows "$real" "$s" "real" > /dev/null
        files=()
        for row in "${rows[@]}"; do files+=("$out/real/results/${row%%|*}/$s.txt"); done
        echo "real $s:"
        python3 analysis/pair_errors.py "$real/poses/$s.txt" "${files[@]}"
      done | tee "$out/real/pairs.txt"
    fi ;;
esac
