#!/usr/bin/env bash
# Installs every Debian package pcl_pwclo needs (Debian 12 "bookworm"). Idempotent; run as root.
#   sudo scripts/install-deps.sh          build, test and benchmark dependencies
set -euo pipefail

packages=(
  # toolchain
  cmake g++ make ninja-build pkg-config git ca-certificates
  # libraries
  libeigen3-dev          # geometry
  libpcl-dev             # PCL 1.13: registration API, baselines, PCD/PLY (pulls VTK, FLANN, Boost)
  libtorch-dev           # libtorch 1.13: the network, autograd, training
  libopenblas0-openmp    # fast BLAS for libtorch (else the reference BLAS, 3-4x slower)
  libgloo-dev            # c10d ProcessGroupGloo for distributed training on CPU
  libcli11-dev           # command lines of every tool
  libgtest-dev libgmock-dev libbenchmark-dev   # tests and micro-benchmarks
  gnuplot-nox            # plots of pwclo_eval and the benchmarks
  python3                # the independent metric reference used to make golden test values
  clang libclang-rt-14-dev   # libFuzzer + ASan/UBSan for the fuzz targets (scripts/fuzz.sh)
)

if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps.sh: run as root (sudo scripts/install-deps.sh)" >&2
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
  exit 0
fi
echo "install-deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
