// The fit closes on every colour the model can make, not only on typical skin (issue 13), on
// the small test table: tones from off-typical and full-range parameter boxes, the nearest
// colour for out-of-gamut input, and that these checks do fail without the closure stage.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/srgb.h"
#include "forward/maps_fixture.h"
#include "inverse/inverse_map.h"
#include "inverse/typical_tones.h"

namespace skinspace {
namespace {

// Issue 13 closure targets (dE00). The colours come from the forward map itself, so an exact
// solution exists and the table's interpolation error does not enter: what is left is the
// fit's own convergence.
constexpr double kClosureMedianDe00 = 0.01;
constexpr double kClosureP99De00 = 0.05;

std::shared_ptr<const ForwardMap> forward_map() {
    static auto f = std::make_shared<const ForwardMap>(testing::maps_table());
    return f;
}

struct Closure {
    double median = 0, p99 = 0;
    double share_above_p99_target = 0;  // of the tones, closure > kClosureP99De00
};

// Closure dE00 recomputed through the forward map, on n tones of `box` at o = 1 and at
// o ~ U[0.3, 1] (fixed seeds).
Closure closure(const InverseMap& inv, const ToneBox& box, size_t n) {
    const ForwardMap& f = inv.forward();
    auto tones = box_tones(f, n, 77, box);
    std::mt19937_64 rng(78);
    std::uniform_real_distribution<double> O(0.3, 1.0);
    std::vector<double> de;
    for (int occluded = 0; occluded < 2; ++occluded)
        for (const SkinParams& p : tones) {
            const double o = occluded ? O(rng) : 1.0;
            const ForwardColor c = f.color(p);
            InverseResult r = inv.invert(o * c.rgb_linear);
            const ForwardColor back = f.color(r.params);
            EXPECT_FALSE(back.clamped);
            de.push_back(ciede2000(xyz_to_lab(r.occlusion * back.xyz, f.white_xyz()), xyz_to_lab(o * c.xyz, f.white_xyz())));
        }
    std::sort(de.begin(), de.end());
    const double above = double(de.end() - std::upper_bound(de.begin(), de.end(), kClosureP99De00));
    return {de[de.size() / 2], de[size_t(0.99 * double(de.size() - 1))], above / double(de.size())};
}

TEST(InverseClosure, ClosesOnOffTypicalTones) {
    InverseMap inv(forward_map());
    Closure c = closure(inv, off_typical_box(), 150);
    EXPECT_LE(c.median, kClosureMedianDe00);
    EXPECT_LE(c.p99, kClosureP99De00);
}

// Over the full ranges of this small table (4 x 2 x 4 x 3 x 3 nodes: a strongly bent multilinear
// surface) a few tones end in a minimum at a corner of the box (oxygenation or blood at a bound)
// that neither the closure stage nor the kNN restarts leave: measured 3 of 300 above 0.05 dE00
// (worst 0.31). The shipped table meets the p99 target itself (inverse_closure_slowtest); here
// the share above it is held to 2 %, against 40 % without the closure stage (measured).
constexpr double kTinyTableShareAbove = 0.02;

TEST(InverseClosure, ClosesOverTheFullTableRanges) {
    InverseMap inv(forward_map());
    Closure c = closure(inv, full_range_box(), 150);
    EXPECT_LE(c.median, kClosureMedianDe00);
    EXPECT_LE(c.share_above_p99_target, kTinyTableShareAbove) << "p99 " << c.p99;
}

// The same check without the closure stage (the fit before issue 13) misses the p99 target:
// the tone set does exercise the wall and the anchor, so the tests above can fail.
TEST(InverseClosure, WithoutTheClosureStageTheTargetIsMissed) {
    InverseOptions o;
    o.prior.closure_prior_scale = 1;
    InverseMap inv(forward_map(), o);
    Closure c = closure(inv, off_typical_box(), 150);
    EXPECT_GT(c.p99, kClosureP99De00);
    const Closure full = closure(inv, full_range_box(), 150);
    EXPECT_GT(full.share_above_p99_target, kTinyTableShareAbove) << "the full-range bound can fail";
    std::printf("without the closure stage: full ranges %.1f %% above %.2f dE00\n", 100 * full.share_above_p99_target, kClosureP99De00);
}

// Out of gamut: the fit gives a colour at least as near (CIELAB dE76) as the best table node
// with its best grey factor, found by brute force over every node.
TEST(InverseClosure, OutOfGamutGetsTheNearestColour) {
    InverseMap inv(forward_map());
    const ForwardMap& f = inv.forward();
    const SkinTable& t = f.table();
    const std::vector<Eigen::Vector3d> colours = {{0.1, 0.3, 0.1}, {0.05, 0.05, 0.3}, {0.9, 0.2, 0.2}, {0.8, 0.8, 0.8}};
    for (const Eigen::Vector3d& rgb : colours) {
        const Eigen::Vector3d target = xyz_to_lab(linear_srgb_to_xyz(rgb), f.white_xyz());
        double best = INFINITY;
        for (size_t i = 0; i < t.nodes(); ++i) {
            const Eigen::Vector3d xyz(t.xyz[3 * i], t.xyz[3 * i + 1], t.xyz[3 * i + 2]);
            for (double o = 1.0; o >= 0.05; o *= 0.97) best = std::min(best, (xyz_to_lab(o * xyz, f.white_xyz()) - target).norm());
        }
        InverseResult r = inv.invert(rgb);
        const double got = (xyz_to_lab(r.occlusion * f.color(r.params).xyz, f.white_xyz()) - target).norm();
        // 1e-3 dE76: the fit's convergence tolerance, far below the distances out of gamut (> 1).
        EXPECT_LE(got, best + 1e-3) << rgb.transpose() << ": nearest node " << best;
        EXPECT_FALSE(r.in_gamut) << rgb.transpose();
    }
}

}  // namespace
}  // namespace skinspace
