#!/usr/bin/env bash
# Installs every Debian package pcl_pwclo needs (Debian 12 "bookworm"). Idempotent.
#   scripts/install-deps.sh          build, test and benchmark dependencies
# As root it installs directly (containers and CI images often have no sudo); as another user it
# re-runs itself through sudo.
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
  libgoogle-perftools-dev  # tcmalloc for the executables (cmake/PwcloMalloc.cmake: training ~4 % faster)
  libcli11-dev           # command lines of every tool
  libnanoflann-dev       # the KD-tree of the network's kNN
  nlohmann-json3-dev     # metrics.json of the metric report
  libgtest-dev libgmock-dev libbenchmark-dev   # tests and micro-benchmarks
  gnuplot-nox            # plots of pwclo_eval and the benchmarks
  python3                # the independent metric reference used to make golden test values
  python3-dev pybind11-dev   # the Python module pcl_pwclo (python/, docs/python.md)
  python3-numpy python3-pytest python3-matplotlib   # its arrays, its tests, the odometry example's plot
  python3-open3d         # the Open3D example (examples/python/open3d_register.py)
  clang libclang-rt-14-dev   # libFuzzer + ASan/UBSan for the fuzz targets (scripts/fuzz.sh)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    echo "install-deps.sh: not root: re-running through sudo to install ${missing[*]}"
    exec sudo -- "$0" "$@"
  fi
  echo "install-deps.sh: installing ${missing[*]} needs root, and sudo is not installed: run this script as root" >&2
  exit 1
fi
echo "install-deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -q
apt-get install -y -q --no-install-recommends "${missing[@]}"
