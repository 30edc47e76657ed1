#include "inverse/typical_tones.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>


namespace skinspace {

// The typical box in the warped axes: the same draws, in the same order, as box_tones makes.
std::vector<SkinParams> typical_tones(const ForwardMap& f, size_t n, uint64_t seed) {
    ToneBox box;
    box.lo = kTypicalSkinMin;
    box.hi = kTypicalSkinMax;
    return box_tones(f, n, seed, box);
}

ToneBox full_range_box() {
    ToneBox b;
    b.lo.fill(-INFINITY);
    b.hi.fill(INFINITY);
    return b;
}

ToneBox off_typical_box() {
    ToneBox b;
    b.lo = kTypicalSkinMin;
    b.hi = kTypicalSkinMax;
    b.lo[1] = 0.5, b.hi[1] = 0.95, b.natural[1] = true;  // eumelanin ratio
    b.lo[3] = 0.5, b.hi[3] = 0.95, b.natural[3] = true;  // oxygenation
    b.lo[4] = 20, b.hi[4] = 300, b.natural[4] = true;    // thickness, um
    return b;
}

std::vector<SkinParams> box_tones(const ForwardMap& f, size_t n, uint64_t seed, const ToneBox& box) {
    std::mt19937_64 rng(seed);
    std::vector<SkinParams> v;
    v.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        std::array<double, kParamCount> a;
        for (int d = 0; d < kParamCount; ++d) {
            const Axis& ax = f.table().grid.axes[size_t(d)];
            const double lo = std::clamp(box.lo[size_t(d)], ax.min, ax.max), hi = std::clamp(box.hi[size_t(d)], lo, ax.max);
            if (box.natural[size_t(d)]) {
                std::uniform_real_distribution<double> U(lo, hi);
                a[size_t(d)] = U(rng);
            } else {
                std::uniform_real_distribution<double> U(warp_forward(ax.warp, lo), warp_forward(ax.warp, hi));
                a[size_t(d)] = std::clamp(warp_inverse(ax.warp, U(rng)), ax.min, ax.max);
            }
        }
        v.push_back(array_to_params(a));
    }
    return v;
}

SkinRamp acceptance_ramp() {
    SkinRamp r;
    r.light.melanin = 0.02;
    r.light.blood = 0.01;
    r.light.thickness_um = 80;
    r.dark.melanin = 0.25;
    r.dark.blood = 0.08;
    r.dark.thickness_um = 180;
    return r;
}

}  // namespace skinspace
