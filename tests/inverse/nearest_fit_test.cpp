// refine.h nearest_fit, the RGB cache's refit (issue 13 continuity), on the small test table.
// Checked against its own optimality conditions, which hold whatever the table: a fit whose cost
//     |dLab|^2 + w |x - x0|^2   (span units)
// is no more than that of a known exact solution x* (cost w |x* - x0|^2) is at least as close to
// the start as x*, and misses the colour by at most sqrt(w) |x* - x0| (dE76).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "color/cielab.h"
#include "forward/maps_fixture.h"
#include "inverse/inverse_map.h"
#include "inverse/refine.h"
#include "inverse/rgb_cache.h"

namespace skinspace {
namespace {

std::shared_ptr<const ForwardMap> forward_map() {
    static auto f = std::make_shared<const ForwardMap>(testing::maps_table());
    return f;
}

// |a - b| in units of each axis' span (warped axes; ln o per unit).
double span_distance(const ForwardMap& f, const FitVector& a, const FitVector& b) {
    double s = 0;
    for (int d = 0; d < kFitDims; ++d) {
        const double span = d < kParamCount ? f.u_max(d) - f.u_min(d) : 1.0;
        s += std::pow((a[d] - b[d]) / span, 2);
    }
    return std::sqrt(s);
}

struct Tone {
    FitVector x;          // exact solution (warped, ln o)
    Eigen::Vector3d lab;  // its colour
};

Tone random_tone(const ForwardMap& f, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> O(0.3, 1.0);
    const SkinParams p = testing::random_typical(rng);
    const double o = O(rng);
    Tone t;
    const WarpedParams u = f.to_warped(p);
    for (int d = 0; d < kParamCount; ++d) t.x[d] = u[d];
    t.x[kParamCount] = std::log(o);
    t.lab = xyz_to_lab(o * f.xyz_warped(u), f.white_xyz());
    return t;
}

TEST(NearestFit, AnExactStartStaysPut) {
    const ForwardMap& f = *forward_map();
    const FitPrior prior = InverseOptions().prior;
    std::mt19937_64 rng(41);
    for (int i = 0; i < 50; ++i) {
        const Tone t = random_tone(f, rng);
        const FitResult r = nearest_fit(f, t.lab, t.x, prior, kNearWeight);
        // Zero colour error and zero Tikhonov term at the start: no step can gain.
        EXPECT_LT(span_distance(f, r.x, t.x), 1e-9) << "tone " << i;
        EXPECT_LT((r.lab - t.lab).norm(), 1e-9) << "tone " << i;
    }
}

// Starts moved off an exact solution by up to 3 % of each span (a cache cell is ~5-10 %).
TEST(NearestFit, IsNoFurtherFromItsStartThanAKnownSolution) {
    const ForwardMap& f = *forward_map();
    const FitPrior prior = InverseOptions().prior;
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> U(-0.03, 0.03);
    // The fit stops when a step gains < 1e-3 of its cost (refine.cpp kClosureGainTol): its cost
    // is then within that share of its local minimum, which the bound's cost caps.
    constexpr double kConvergenceSlack = 1.001;
    int moved = 0;
    for (int i = 0; i < 200; ++i) {
        const Tone t = random_tone(f, rng);
        FitVector x0 = t.x;
        for (int d = 0; d < kFitDims; ++d) {
            const double span = d < kParamCount ? f.u_max(d) - f.u_min(d) : 1.0;
            const double lo = d < kParamCount ? f.u_min(d) : std::log(prior.min_occlusion);
            const double hi = d < kParamCount ? f.u_max(d) : 0.0;
            x0[d] = std::clamp(t.x[d] + U(rng) * span, lo, hi);
        }
        const double d_star = span_distance(f, t.x, x0);
        const FitResult r = nearest_fit(f, t.lab, x0, prior, kNearWeight);
        const double d_fit = span_distance(f, r.x, x0);
        const double de76 = (r.lab - t.lab).norm();
        const double cost = de76 * de76 + kNearWeight * d_fit * d_fit;
        EXPECT_LE(cost, kConvergenceSlack * kNearWeight * d_star * d_star) << "tone " << i;
        EXPECT_LE(d_fit, std::sqrt(kConvergenceSlack) * d_star) << "tone " << i;
        EXPECT_LE(de76, std::sqrt(kConvergenceSlack * kNearWeight) * d_star) << "tone " << i;
        moved += d_fit > 1e-6;
    }
    EXPECT_GT(moved, 150) << "the starts were off the family, so the fit must move most of them";
}

}  // namespace
}  // namespace skinspace
