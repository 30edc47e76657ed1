#include "inverse/typical_tones.h"

#include <algorithm>
#include <array>
#include <random>

#include "inverse/refine.h"

namespace skinspace {

std::vector<SkinParams> typical_tones(const ForwardMap& f, size_t n, uint64_t seed) {
    const FitPrior box;
    std::mt19937_64 rng(seed);
    std::vector<SkinParams> v;
    v.reserve(n);
    for (size_t i = 0; i < n; ++i) {
        std::array<double, kParamCount> a;
        for (int d = 0; d < kParamCount; ++d) {
            const Axis& ax = f.table().grid.axes[size_t(d)];
            std::uniform_real_distribution<double> U(warp_forward(ax.warp, std::max(box.typical_min[size_t(d)], ax.min)),
                                                     warp_forward(ax.warp, std::min(box.typical_max[size_t(d)], ax.max)));
            a[size_t(d)] = warp_inverse(ax.warp, U(rng));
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
