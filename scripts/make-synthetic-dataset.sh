#!/usr/bin/env bash
# shellcheck disable=SC2046  # pwclo_test_sequence_args prints words
# Writes the synthetic KITTI-layout dataset that the shipped model is trained and tested on
# (docs/model-card.md): train 00-05, validation 06, held-out test 07-10 (seeds never used in
# training). Usage: scripts/make-synthetic-dataset.sh ROOT [frame-scale (default 1.0)] [threads]
set -euo pipefail
cd "$(dirname "$0")/.."
# shellcheck source=scripts/lib/benchmark-common.sh
source scripts/lib/benchmark-common.sh
root=${1:?usage: scripts/make-synthetic-dataset.sh ROOT [frame-scale] [threads]}
scale=${2:-1.0}
threads=${3:-1}
synth=${PWCLO_SYNTH:-build/pwclo_synth}
frames() { python3 -c "print(max(20, int($1 * $scale)))"; }
gt=data/kitti_gt_poses
run() { "$synth" --out "$root" --threads "$threads" --overwrite --quiet "$@"; }
# The test split's presets and seeds live in scripts/lib/benchmark-common.sh (benchmark.sh uses them too).
#          sequence     preset / trajectory                              seed       frames
run --sequence 00 --preset urban                                   --seed 101 --frames "$(frames 600)"
run --sequence 01 --preset country                                 --seed 102 --frames "$(frames 600)"
run --sequence 02 --preset highway                                 --seed 103 --frames "$(frames 400)"
run --sequence 03 --preset urban   --trajectory $gt/00.txt         --seed 104 --frames "$(frames 600)"
run --sequence 04 --preset country --trajectory $gt/05.txt         --seed 105 --frames "$(frames 600)"
run --sequence 05 --preset urban   --trajectory $gt/08.txt --trajectory-start 1000 --seed 106 --frames "$(frames 600)"
run --sequence 06 --preset urban                                   --seed 107 --frames "$(frames 300)"   # validation
run --sequence 07 $(pwclo_test_sequence_args 07) --frames "$(frames 400)"   # test
run --sequence 08 $(pwclo_test_sequence_args 08) --frames "$(frames 400)"   # test
run --sequence 09 $(pwclo_test_sequence_args 09) --frames "$(frames 400)"   # test
run --sequence 10 $(pwclo_test_sequence_args 10) --frames "$(frames 300)"   # test
echo "wrote $root (sequences 00-10)"
