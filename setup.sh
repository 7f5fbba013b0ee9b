#!/usr/bin/env bash
# ImpactFit setup: installs what is missing (Debian packages), configures and
# builds, then runs one job.
#   ./setup.sh run    the main job on its default
#   ./setup.sh test   the whole test suite (what CI runs)
#   ./setup.sh build  only install and build
# Idempotent and fast when everything is present. Build folder: ./build
# (override with BUILD_DIR=...).
set -euo pipefail
cd "$(dirname "$0")"
job="${1:-build}"
build_dir="${BUILD_DIR:-build}"

packages=(
  cmake make g++ git pkg-config
  libceres-dev libeigen3-dev libhdf5-dev libcli11-dev nlohmann-json3-dev libboost-math-dev
  libtomlplusplus-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3-numpy python3-matplotlib  # the recalibration report's figures
  pybind11-dev python3-pybind11 python3-dev  # the Python module (optional for the build)
  python3-h5py  # the dataset schema test (tests/data/dataset_schema_test.py)
  openmpi-bin libopenmpi-dev  # optional for the build: `campaign --mpi` and its test
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build_dir" -j "$jobs" >&2

case "$job" in
  run)
    # The main job: the recalibration from the bundled paper-resolution
    # records (features -> fits -> validation -> report with its verdict and
    # figures), the DEM re-simulating two of them; into recalibration/.
    "$build_dir/bin/impactfit" recalibrate --resume
    ;;
  test)
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs"
    ;;
  build) ;;
  *)
    echo "usage: ./setup.sh [run|test|build]" >&2
    exit 2
    ;;
esac
