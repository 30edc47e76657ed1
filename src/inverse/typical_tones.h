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

// n tones in the box [lo, hi] (natural units, clamped to the table's ranges; +-inf for an
// axis's full range), from std::mt19937_64(seed), one draw per axis in axis order: uniform in
// natural units on the axes where natural[d], else uniform in the table's warped axis.
// The issue 13 acceptance sets: full_range_box() (the whole table, warped) and
// off_typical_box() (eumelanin ratio and oxygenation U(0.5, 0.95) and thickness U(20, 300) um,
// natural; melanin and blood over the typical box, warped).
struct ToneBox {
    ParamArray lo, hi;
    std::array<bool, kParamCount> natural{};
};
ToneBox full_range_box();
ToneBox off_typical_box();
std::vector<SkinParams> box_tones(const ForwardMap& forward, size_t n, uint64_t seed, const ToneBox& box);

struct SkinRamp {
    SkinParams light, dark;
};
SkinRamp acceptance_ramp();

}  // namespace skinspace
