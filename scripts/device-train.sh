#!/usr/bin/env bash
# One prepared training run on a GPU machine that has PyTorch (its libtorch and CMake config), nvcc,
# CMake and ninja, but no PCL, no Eigen, no CLI11 and no internet (the project's device machine):
#   1. builds pwclo_synth and pwclo_train against PyTorch's libtorch with PWCLO_WITH_PCL=OFF,
#   2. writes the synthetic training and validation sequences (scripts/make-synthetic-dataset.sh),
#   3. trains on CUDA until MINUTES have passed (pwclo_train --time-limit: it then validates and
#      writes the checkpoint and final model; --resume when RUN_DIR already holds a checkpoint), and
#   4. copies checkpoint.pt, best.pwclo, final.pwclo (if any), the logs and loss.png to $OUT (8 files
#      at most come back from the device machine: these seven and device.log).
#
# Here, once (copies the Eigen and CLI11 headers with their CMake configs into the git-ignored
# .eigen/ so that they travel with the tree):
#   scripts/device-train.sh --prepare
# There (one call; carry .eigen, and the previous run's folder to continue it):
#   scripts/device-train.sh MINUTES [NUM_POINTS (default 8192)] [RUN_DIR (default device_run)]
# e.g. run(command="scripts/device-train.sh 6", carry=[".eigen"], timeout_s=600)
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "${1:-}" = "--prepare" ]; then
  for f in /usr/include/eigen3 /usr/share/eigen3/cmake /usr/include/CLI /usr/share/cmake/CLI11 \
    /usr/include/nanoflann.hpp /usr/share/nanoflann/cmake /usr/include/nlohmann /usr/share/cmake/nlohmann_json; do
    [ -e "$f" ] || { echo "$0: $f is missing: install libeigen3-dev, libcli11-dev, libnanoflann-dev and nlohmann-json3-dev (scripts/install-deps.sh)" >&2; exit 2; }
  done
  rm -rf .eigen && mkdir -p .eigen/include .eigen/share/eigen3 .eigen/share/cmake .eigen/share/nanoflann
  cp -r /usr/include/eigen3 .eigen/include/ && cp -r /usr/share/eigen3/cmake .eigen/share/eigen3/
  cp -r /usr/include/CLI .eigen/include/ && cp -r /usr/share/cmake/CLI11 .eigen/share/cmake/
  cp /usr/include/nanoflann.hpp .eigen/include/ && cp -r /usr/share/nanoflann/cmake .eigen/share/nanoflann/
  cp -r /usr/include/nlohmann .eigen/include/ && cp -r /usr/share/cmake/nlohmann_json .eigen/share/cmake/
  du -sh .eigen
  exit 0
fi

minutes=${1:?"usage: $0 MINUTES [NUM_POINTS] [RUN_DIR]   or   $0 --prepare"}
points=${2:-8192}
run_dir=${3:-device_run}
out=${OUT:-device_out}
[ -d .eigen/include/eigen3 ] || { echo "$0: .eigen/ not found: run '$0 --prepare' here and carry .eigen" >&2; exit 2; }
mkdir -p "$out"
log="$out/device.log"
exec > >(tee -a "$log") 2>&1
t0=$(date +%s)
stamp() { echo "[$(( $(date +%s) - t0 )) s] $*"; }

nvidia-smi --query-gpu=name,memory.total,driver_version --format=csv,noheader || true
# Smoke test on a CPU machine with Debian's libtorch: PWCLO_TORCH_DIR=/usr/lib/x86_64-linux-gnu/cmake/Torch
# PWCLO_DEVICE=cpu PWCLO_DATA_SCALE=0.04 OUT=/tmp/dev scripts/device-train.sh 3 512 /tmp/dev_run
if [ -n "${PWCLO_TORCH_DIR:-}" ]; then
  torch_dir=$PWCLO_TORCH_DIR
else
  torch_dir=$(python3 -c 'import torch; print(torch.utils.cmake_prefix_path)')/Torch
  stamp "torch $(python3 -c 'import torch; print(torch.__version__, torch.version.cuda)')"
fi
cmake -S . -B build-device -G Ninja -DCMAKE_BUILD_TYPE=Release -DPWCLO_WITH_PCL=OFF \
  -DPWCLO_BUILD_TESTS=OFF -DPWCLO_BUILD_EXAMPLES=OFF -DTorch_DIR="$torch_dir" \
  -DCMAKE_PREFIX_PATH="$PWD/.eigen" -DCMAKE_CUDA_ARCHITECTURES=90 > /tmp/pwclo_cmake.log 2>&1 \
  || { tail -30 /tmp/pwclo_cmake.log; exit 1; }
ninja -C build-device pwclo_synth pwclo_train > /tmp/pwclo_build.log 2>&1 || { tail -40 /tmp/pwclo_build.log; exit 1; }
stamp "built"

data=${PWCLO_DATA:-/tmp/pwclo_synth_data}
[ -d "$data/sequences/06" ] || PWCLO_SYNTH=build-device/pwclo_synth scripts/make-synthetic-dataset.sh "$data" "${PWCLO_DATA_SCALE:-1.0}" "$(nproc)"
stamp "data written"

resume=()
[ -f "$run_dir/checkpoint.pt" ] && resume=(--resume)
budget=$(( minutes * 60 - ($(date +%s) - t0) ))
[ "$budget" -gt 30 ] || { echo "$0: no time left to train (budget ${minutes} min)"; exit 1; }
stamp "training for $budget s (N = $points, ${resume[*]:-fresh})"
set +e
# --time-limit ends the run after a step with validation, checkpoint and final model; timeout is
# only the backstop (SIGINT does the same once more).
timeout -s INT $(( budget + 60 )) build-device/pwclo_train --dataset "$data" --train 00-05 --val 06 --num-points "$points" \
  --device "${PWCLO_DEVICE:-cuda}" --steps 1000000 --checkpoint-every 100 --validate-every 500 --log-every 10 --workers 8 \
  --time-limit "$(python3 -c "print($budget / 60)")" --out "$run_dir" "${resume[@]}" --quiet
status=$?
set -e
stamp "pwclo_train ended with status $status"
for f in checkpoint.pt best.pwclo final.pwclo train_log.csv val_log.csv config.txt loss.png; do
  [ -f "$run_dir/$f" ] && cp "$run_dir/$f" "$out/"
done
ls -la "$out"
