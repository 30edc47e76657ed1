#pragma once
// The held-out tones and the ramp of the issue 4 acceptance figures, in one place so that the
// slow tests and the measurement tools under tools/bench draw exactly the same colours.
//
// typical_tones: n tones uniform in the table's warped axes over MODEL.md's typical-skin box
// (FitPrior's typical_min / typical_max, clamped to the table's ranges), from
// std::mt19937_64(seed), one uniform_real_distribution draw per axis in axis order. The same seed
// gives the same tones on every platform with the same standard library.
// acceptance_ramp: light skin (melanin 0.02, blood 0.01, 80 um) to dark skin (0.25, 0.08,
// 180 um), the other parameters at their defaults, o = 1.
// Pure functions; thread-safe.
#include <cstdint>
#include <vector>

#include "forward/forward_map.h"

namespace skinspace {

std::vector<SkinParams> typical_tones(const ForwardMap& forward, size_t n, uint64_t seed);

struct SkinRamp {
    SkinParams light, dark;
};
SkinRamp acceptance_ramp();

}  // namespace skinspace
