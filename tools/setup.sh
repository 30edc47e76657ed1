#!/usr/bin/env bash
# Sets up skinspace on a Debian 12 machine: installs the build dependencies with apt-get
# (only what is missing, so a second run is quick), then configures and builds (Release, with
# MPI: SKINSPACE_MPI=ON).
#
#   bash tools/setup.sh            install + build into ./build
#   bash tools/setup.sh --test     ... then run the fast test suite (ctest -LE slow, the Python
#                                  package's pytest suite included) and the install check
#                                  (tools/check_install.sh: install to a temporary prefix, build
#                                  and run the CMake / pkg-config consumer and the Python import)
#   bash tools/setup.sh --slow     ... then run the slow accuracy suite (ctest -L slow)
#
# BUILD_DIR overrides ./build; JOBS the parallel build jobs (default: nproc).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libopencolorio-dev opencolorio-tools libhdf5-dev
  libgtest-dev libbenchmark-dev libcli11-dev libtomlplusplus-dev libomp-dev
  liblz4-dev libflann-dev libopenexr-dev libopenimageio-dev openexr
  nlohmann-json3-dev python3-matplotlib python3-numpy chromium
  libopenmpi-dev openmpi-bin
  pybind11-dev python3-dev python3-pytest
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}" >&2
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >&2
fi

build_dir=${BUILD_DIR:-build}
jobs=${JOBS:-$(nproc)}
# MPI is built in (mpirun -np N skinspace bake ...); a run without mpirun never starts MPI.
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DSKINSPACE_MPI=ON >&2
cmake --build "$build_dir" -j "$jobs" >&2

case "${1:-}" in
  --test)
    ctest --test-dir "$build_dir" -LE slow --output-on-failure -j "$jobs" --timeout 600
    BUILD_DIR="$build_dir" bash tools/check_install.sh ;;
  --slow) ctest --test-dir "$build_dir" -L slow --output-on-failure --timeout 3600 ;;
  "") ;;
  *) echo "setup: unknown option '$1' (use --test or --slow)" >&2; exit 2 ;;
esac
