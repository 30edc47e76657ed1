#!/usr/bin/env bash
# The fast test suite under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/), MPI
# included (the MPI tests run mpirun on the sanitized binary), plus the fuzz corpus replays.
# UB is fatal (-fno-sanitize-recover). Leak detection is off: not yet triaged for the
# libraries' (OCIO, HDF5, OpenMPI) process-lifetime allocations.
# The Python module is left out (an ASan runtime cannot be loaded into an unsanitized python3).
# -O1 -g1: about the speed of -O2 under ASan at a shorter build; no benchmarks are built.
# ASAN_BUILD_DIR overrides build-asan; JOBS the parallel jobs (default: nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${ASAN_BUILD_DIR:-build-asan}
jobs=${JOBS:-$(nproc)}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Asan -DSKINSPACE_BUILD_BENCH=OFF -DSKINSPACE_PYTHON=OFF -DSKINSPACE_MPI=ON \
  -DCMAKE_CXX_FLAGS="-O1 -g1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" >&2
cmake --build "$build_dir" -j "$jobs" >&2
ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir "$build_dir" -LE slow --output-on-failure -j "$jobs" --timeout 900
