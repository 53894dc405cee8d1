#!/usr/bin/env bash
# shellcheck disable=SC2046  # pwclo_test_sequence_args prints words
# Writes the synthetic KITTI-layout dataset that the shipped model is trained and tested on
# (docs/model-card.md): train 00-05, validation 06, held-out test 07-10 (seeds never used in
# training). Usage: scripts/make-synthetic-dataset.sh ROOT [frame-scale (default 1.0)] [threads] [mixture]
# With a 4th argument "mixture" (or PWCLO_SYNTH_MIXTURE=1) it also writes the training sequences
# 11-22: the other sensors (HDL-32E, VLP-16, VLP-32C, OS1-64, OS1-128), the parking preset and
# mount heights of 0.5-2 m and pitches of a few degrees (docs/synthetic-data.md, "Mixture");
# PWCLO_MIXTURE_HOLDOUT=SENSOR leaves that sensor's sequences out (to test on it). With a 4th
# argument "vibration" it writes, after 00-10, the training sequences 23-28: the presets and routes
# of 00-05 with new seeds and road vibration (pwclo_synth --vibration 0.3: physically rendered
# per-frame pitch and roll; docs/synthetic-data.md, "Vibration"). Sequences 00-10 are the same in
# every mode.
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib/benchmark-common.sh
source scripts/lib/benchmark-common.sh
root=${1:?usage: scripts/make-synthetic-dataset.sh ROOT [frame-scale] [threads] [mixture]}
scale=${2:-1.0}
threads=${3:-1}
mixture=${4:-}
[ -z "$mixture" ] && [ "${PWCLO_SYNTH_MIXTURE:-0}" = 1 ] && mixture=mixture
case $mixture in
  ""|none) mixture="" ;;
  mixture|vibration) ;;
  *) pwclo_die "4th argument '$mixture': use 'mixture' or 'vibration' (or leave it out)" ;;
esac
holdout=${PWCLO_MIXTURE_HOLDOUT:-}
if [ -n "$holdout" ]; then
  [ "$mixture" = mixture ] || pwclo_die "PWCLO_MIXTURE_HOLDOUT=$holdout needs the mixture mode (4th argument 'mixture')"
  case $holdout in
    hdl64|hdl32|vlp16|vlp32c|os1-64|os1-128) ;;
    *) pwclo_die "PWCLO_MIXTURE_HOLDOUT=$holdout: not a sensor; use hdl64, hdl32, vlp16, vlp32c, os1-64 or os1-128" ;;
  esac
fi
synth=${PWCLO_SYNTH:-build/pwclo_synth}
frames() { python3 -c "print(max(20, int($1 * $scale)))"; }
gt=data/kitti_gt_poses
run() { "$synth" --out "$root" --threads "$threads" --overwrite --quiet "$@"; }
# The test split's presets and seeds live in scripts/lib/benchmark-common.sh (benchmark.sh uses them too).
# The six training sequences: training_set FIRST SEED [pwclo_synth options...] writes sequences
# FIRST..FIRST+5 with seeds SEED..SEED+5 (00-05: training_set 0 101).
training_set() {
  local first=$1 seed=$2
  shift 2
  seq_name() { printf '%02d' $((first + $1)); }
  #   sequence                   preset / trajectory                              seed                 frames
  run --sequence "$(seq_name 0)" --preset urban                                   --seed $((seed + 0)) --frames "$(frames 600)" "$@"
  run --sequence "$(seq_name 1)" --preset country                                 --seed $((seed + 1)) --frames "$(frames 600)" "$@"
  run --sequence "$(seq_name 2)" --preset highway                                 --seed $((seed + 2)) --frames "$(frames 400)" "$@"
  run --sequence "$(seq_name 3)" --preset urban   --trajectory $gt/00.txt         --seed $((seed + 3)) --frames "$(frames 600)" "$@"
  run --sequence "$(seq_name 4)" --preset country --trajectory $gt/05.txt         --seed $((seed + 4)) --frames "$(frames 600)" "$@"
  run --sequence "$(seq_name 5)" --preset urban   --trajectory $gt/08.txt --trajectory-start 1000 --seed $((seed + 5)) --frames "$(frames 600)" "$@"
}
training_set 0 101
run --sequence 06 --preset urban                                   --seed 107 --frames "$(frames 300)"   # validation
run --sequence 07 $(pwclo_test_sequence_args 07) --frames "$(frames 400)"   # test
run --sequence 08 $(pwclo_test_sequence_args 08) --frames "$(frames 400)"   # test
run --sequence 09 $(pwclo_test_sequence_args 09) --frames "$(frames 400)"   # test
run --sequence 10 $(pwclo_test_sequence_args 10) --frames "$(frames 300)"   # test
if [ -z "$mixture" ]; then
  echo "wrote $root (sequences 00-10)"
  exit 0
fi
if [ "$mixture" = vibration ]; then
  # Seeds 501-506, used nowhere else; the presets and routes of 00-05, shaken (0.3 deg a frame).
  training_set 23 501 --vibration 0.3
  echo "wrote $root (sequences 00-10 and the vibration set); train with: --train 00-05,23-28 --val 06"
  exit 0
fi
# The mixture: training sequences of other sensors, mounts and the parking preset (seeds 401-412,
# used nowhere else: 301 and 302 are the main job's and the refinement benchmark's held-out seeds).
train="00-05"
mix() {  # mix SEQUENCE SENSOR ARGS...
  local seq=$1 sensor=$2
  shift 2
  if [ "$sensor" = "$holdout" ]; then echo "left out sequence $seq ($sensor held out)"; return; fi
  run --sequence "$seq" --sensor "$sensor" "$@"
  train="$train,$seq"
}
#   sequence sensor  preset                mount (m, deg)                       seed       frames
mix 11 hdl32   --preset urban   --mount-height 1.84                     --seed 401 --frames "$(frames 600)"
mix 12 hdl32   --preset parking --mount-height 1.2                      --seed 402 --frames "$(frames 600)"
mix 13 vlp16   --preset urban   --mount-height 1.73                     --seed 403 --frames "$(frames 600)"
mix 14 vlp16   --preset parking --mount-height 0.6                      --seed 404 --frames "$(frames 600)"
mix 15 vlp32c  --preset country --mount-height 1.9                      --seed 405 --frames "$(frames 600)"
mix 16 vlp32c  --preset parking --mount-height 1.0 --mount-pitch 3      --seed 406 --frames "$(frames 600)"
mix 17 os1-64  --preset urban   --mount-height 1.8                      --seed 407 --frames "$(frames 600)"
mix 18 os1-64  --preset parking --mount-height 0.8                      --seed 408 --frames "$(frames 600)"
mix 19 os1-128 --preset highway --mount-height 2.0                      --seed 409 --frames "$(frames 400)"
mix 20 os1-128 --preset parking --mount-height 1.5 --mount-pitch -2     --seed 410 --frames "$(frames 600)"
mix 21 hdl64   --preset parking                                         --seed 411 --frames "$(frames 600)"
mix 22 vlp16   --preset urban   --mount-height 0.5 --mount-pitch 4      --seed 412 --frames "$(frames 600)"
echo "wrote $root (sequences 00-10 and the mixture); train with: --train $train --val 06"
