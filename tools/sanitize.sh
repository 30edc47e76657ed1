#!/usr/bin/env bash
# The fast test suite under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/).
# UB is fatal (-fno-sanitize-recover). Leak detection is off: not yet triaged for the
# libraries' (OCIO, HDF5) process-lifetime allocations.
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${ASAN_BUILD_DIR:-build-asan}
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSKINSPACE_BUILD_BENCH=OFF \
  -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined" >&2
cmake --build "$build_dir" -j "$(nproc)" >&2
ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir "$build_dir" -LE slow --output-on-failure -j "$(nproc)" --timeout 900
