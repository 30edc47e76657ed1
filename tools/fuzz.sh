#!/usr/bin/env bash
# libFuzzer + ASan + UBSan builds of the parsers (tests/fuzz), with clang-14 from Debian.
#
#   bash tools/fuzz.sh build                 configure + build the targets into build-fuzz/
#   bash tools/fuzz.sh run TARGET [SECONDS]  fuzz one target (default 600 s) at nice 19
#   bash tools/fuzz.sh all [SECONDS]         every target in turn (never two at once)
#
# Targets: table_loader (read_table), config (model + bake TOML), spectra_csv (measured
# spectra CSV), image_input (the image reader of `skinspace invert IMAGE`: EXR, PNG, JPEG, TIFF), maps (the maps EXR
# read by `reconstruct` / `edit`). A run starts from tests/fuzz/TARGET/seeds and its regressions/, keeps its
# growing corpus in build-fuzz/corpus/TARGET, writes crashes to build-fuzz/artifacts/TARGET/
# and its log (final stats: executions, cov, ft) to build-fuzz/logs/TARGET.log.
# A crash found: fix the library, copy the artifact into tests/fuzz/TARGET/regressions/ (the
# CTest FuzzReplay.TARGET replays it in every normal build).
# FUZZ_BUILD_DIR overrides build-fuzz; JOBS the parallel build jobs (default: nproc);
# FUZZ_ARGS extra libFuzzer flags (e.g. "-fork=1 -ignore_crashes=1" to keep going after a
# crash in a library we cannot fix, see tests/fuzz/README.md); FUZZ_SEEDS_ONLY=1 starts from
# seeds/ alone (not regressions/).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${FUZZ_BUILD_DIR:-build-fuzz}
targets=(table_loader config spectra_csv image_input maps)

build() {
  if ! command -v clang++-14 > /dev/null; then
    SUDO=""
    [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends clang-14 libclang-rt-14-dev libomp-14-dev >&2
  fi
  # A build type of its own ("Fuzz", no preset flags): -O1 keeps the sanitizers' reports
  # readable at a good execution rate. UB is fatal so that the fuzzer records it as a crash.
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_CXX_COMPILER=clang++-14 \
    -DSKINSPACE_FUZZ=ON -DSKINSPACE_BUILD_TESTS=OFF -DSKINSPACE_BUILD_BENCH=OFF \
    -DCMAKE_CXX_FLAGS="-O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined" >&2
  cmake --build "$build_dir" -j "${JOBS:-$(nproc)}" --target "${targets[@]/#/fuzz_}" >&2
}

run() {
  local t=$1 secs=${2:-600}
  [ -x "$build_dir/tests/fuzz/fuzz_$t" ] || build
  local corpus=$build_dir/corpus/$t artifacts=$build_dir/artifacts/$t/ log=$build_dir/logs/$t.log
  mkdir -p "$corpus" "$artifacts" "$(dirname "$log")"
  local dirs=(tests/fuzz/$t/seeds)
  [ -d tests/fuzz/$t/regressions ] && [ -z "${FUZZ_SEEDS_ONLY:-}" ] && dirs+=(tests/fuzz/$t/regressions)
  echo "fuzz: $t for ${secs}s, log $log" >&2
  # Leak detection off: HDF5 and OCIO keep process-lifetime allocations (as tools/sanitize.sh).
  # -rss_limit_mb / -malloc_limit_mb: an input that makes the parser allocate gigabytes is a bug.
  ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=print_stacktrace=1 \
    nice -n 19 "$build_dir/tests/fuzz/fuzz_$t" "$corpus" "${dirs[@]}" \
    -max_total_time="$secs" -print_final_stats=1 -timeout=20 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
    -artifact_prefix="$artifacts" ${FUZZ_ARGS:-} 2>&1 | tee "$log" | grep -E "^#[0-9]+[[:space:]]+(INITED|DONE)|^stat::|ERROR|SUMMARY|Test unit written|crashes:" >&2
}

case "${1:-}" in
  build) build ;;
  run) [ $# -ge 2 ] || { echo "fuzz: run needs a target: ${targets[*]}" >&2; exit 2; }; run "$2" "${3:-600}" ;;
  all) for t in "${targets[@]}"; do run "$t" "${2:-600}"; done ;;
  *) echo "usage: bash tools/fuzz.sh build | run TARGET [SECONDS] | all [SECONDS]  (targets: ${targets[*]})" >&2; exit 2 ;;
esac
