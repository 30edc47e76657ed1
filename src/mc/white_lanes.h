#pragma once
// The white walk kernel (internal to src/mc; see white.h for the estimator): one batch of
// walks, traced kLanes at a time in structure-of-arrays form so that the compiler vectorises
// the per-event work over walks. Dispatched at run time (__builtin_cpu_supports) to AVX-512,
// AVX2 or baseline x86-64 code, so the build needs no -march and runs on any x86-64; every
// variant gives bitwise the same walks (lane_math.h, -ffp-contract=off; checked by
// tests/mc/white_dispatch_test.cpp), so a table does not depend on the machine's vector width.
//
// Random numbers: lane l of batch b has its own xoshiro256+ generator seeded from
// (seed, stream, b * kLanes + l) (rng.h); a lane runs one walk after another, and a lane whose
// walk ends takes the next walk of the batch. Walks are recorded in the order they end (lanes
// scanned in order after each step), which depends only on (seed, stream, batch).
// Thread-safety: pure function of its arguments; writes only `out`.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mc/medium.h"

namespace skinspace::mc::detail {

// Walks traced side by side: 8 doubles = one AVX-512 register (two AVX2 registers).
inline constexpr int kLanes = 8;

struct WhiteBatchOut {
    std::vector<float> weight, path_total, path_epi;        // top exits
    std::vector<float> t_weight, t_path_total, t_path_epi;  // bottom exits
    uint64_t capped = 0;
    double capped_bound = 0;
    uint64_t events = 0;
};

struct WhiteRun {
    const Medium* medium = nullptr;      // validated
    const double* thickness_cm = nullptr;  // K sorted, >= 0
    size_t thickness_count = 0;
    double mu_a_min_per_cm = 0;          // roulette bound (0: no roulette)
    uint64_t max_events_per_walk = 0;
    double roulette_threshold = kWhiteRouletteThreshold;  // in (0, 1)
};

// Traces walks [0, count) of batch `batch` into `out` with the best variant this CPU runs.
void trace_white_batch(const WhiteRun& run, uint64_t seed, uint64_t stream, uint64_t batch,
                       uint64_t count, WhiteBatchOut& out);

// The variants, for tests: a variant must only be called where kernel_isa_supported says so.
enum class KernelIsa { Baseline, Avx2, Avx512 };
bool kernel_isa_supported(KernelIsa isa);
KernelIsa best_kernel_isa();
void trace_white_batch_with(KernelIsa isa, const WhiteRun& run, uint64_t seed, uint64_t stream,
                            uint64_t batch, uint64_t count, WhiteBatchOut& out);

}  // namespace skinspace::mc::detail
