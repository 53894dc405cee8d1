#!/usr/bin/env bash
# Reproduces the accuracy table of docs/model-card.md: held-out synthetic test sequences 07-10
# (seeds 201-204, never used in training; generated into DATA_ROOT where missing), PWCLO-Net with
# a given model (1 thread, both guess policies) beside PCL's ICP point-to-point, point-to-plane,
# GICP and NDT, then pwclo_eval; scripts/benchmark.sh does the work.
# Usage: scripts/model-card-eval.sh DATA_ROOT OUT_DIR MODEL [frames per sequence (default 120)] [methods]
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib/benchmark-common.sh
source scripts/lib/benchmark-common.sh
case ${1:-} in -h | --help) pwclo_print_header "$0"; exit 0 ;; esac
[ $# -ge 3 ] || pwclo_die "usage: scripts/model-card-eval.sh DATA_ROOT OUT_DIR MODEL [frames (default 120)] [methods]"
root=$1 out=$2 model=$3 frames=${4:-120}
methods=${5:-"pwclo icp icp_plane gicp ndt"}
exec scripts/benchmark.sh --data "$root" --generate --out "$out" --model "$model" --frames "$frames" \
  --methods "${methods// /,}" --threads 1 --guesses constant-velocity,identity
