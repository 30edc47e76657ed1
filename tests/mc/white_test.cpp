// White walk tallies (src/mc/white.h): conservation without absorption, the multi-thickness
// path tally, and argument checks.
#include "mc/white.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "mc/analog.h"

namespace skinspace::mc {
namespace {

Medium skin(double mu_s = 200, double g = 0.85) {
    Medium m;
    m.mu_s_per_cm = mu_s;
    m.g = g;
    return m;
}

// Without absorption every walk either leaves through the top or is cut by the cap, so
// index-matched and semi-infinite R = 1 - capped / launched exactly (no statistical error).
// The small cap makes the cut fraction visible.
TEST(White, NoAbsorptionConservesWalks) {
    WalkLimits limits;
    limits.max_events_per_walk = 20'000;
    const WhiteWalks w = trace_white(skin(), {50e-4}, 0.0, 20'000, 3, 0, limits);
    EXPECT_GT(w.walks_capped, 0u);
    EXPECT_EQ(w.weight.size() + w.walks_capped, w.walks_launched);
    EXPECT_TRUE(w.transmitted_weight.empty());
    const Estimate e = reweight_white(w, 0, 0.0, 0.0);
    const double cut_fraction = static_cast<double>(w.walks_capped) / static_cast<double>(w.walks_launched);
    EXPECT_DOUBLE_EQ(e.R, 1.0 - cut_fraction);
    EXPECT_DOUBLE_EQ(e.R_cap_bias_bound, cut_fraction);
    std::printf("  capped fraction at 2e4 events: %.4g\n", cut_fraction);

    // The analog estimator obeys the same law.
    const Estimate a = simulate_analog(skin(), 50e-4, 0.0, 0.0, 20'000, 3, 1, limits);
    EXPECT_DOUBLE_EQ(a.R, 1.0 - static_cast<double>(a.walks_capped) / 20'000.0);
}

// The same walks (same seed and stream) tallied for one thickness or for a list containing it
// give the same path lengths: the trajectory does not depend on the thicknesses, and the
// difference-array tally equals the direct one (up to float rounding of the sums).
TEST(White, MultiThicknessTallyMatchesSingle) {
    const std::vector<double> list = {0.0, 10e-4, 10e-4, 37e-4, 120e-4, 350e-4};
    const WhiteWalks all = trace_white(skin(), list, 1.0, 5'000, 9, 4);
    ASSERT_EQ(all.path_epi_cm.size(), all.weight.size() * list.size());
    for (size_t k = 0; k < list.size(); ++k) {
        const WhiteWalks one = trace_white(skin(), {list[k]}, 1.0, 5'000, 9, 4);
        ASSERT_EQ(one.weight.size(), all.weight.size());
        for (size_t i = 0; i < one.weight.size(); ++i) {
            ASSERT_EQ(one.path_total_cm[i], all.path_total_cm[i]);
            const float l = all.path_epi_cm[i * list.size() + k];
            ASSERT_NEAR(one.path_epi_cm[i], l, 1e-6f * all.path_total_cm[i] + 1e-9f)
                << "walk " << i << " thickness " << list[k];
            // Path above t is non-decreasing in t and bounded by the total.
            if (k > 0) {
                ASSERT_GE(l, all.path_epi_cm[i * list.size() + k - 1] - 1e-7f * all.path_total_cm[i]);
            }
            ASSERT_LE(l, all.path_total_cm[i] * (1 + 1e-6f));
        }
    }
    // Zero thickness: no path in the epidermis. Infinite-ish thickness: all of it.
    for (size_t i = 0; i < all.weight.size(); ++i) ASSERT_EQ(all.path_epi_cm[i * list.size()], 0.0f);
}

// Reweighting with equal absorption in both layers does not depend on the thickness.
TEST(White, EqualLayersIndependentOfThickness) {
    const WhiteWalks w = trace_white(skin(), {10e-4, 100e-4, 350e-4}, 2.0, 4'000, 5, 0);
    const double r0 = reweight_white(w, 0, 2.0, 2.0).R;
    EXPECT_NEAR(reweight_white(w, 1, 2.0, 2.0).R, r0, 1e-6);
    EXPECT_NEAR(reweight_white(w, 2, 2.0, 2.0).R, r0, 1e-6);
    // More epidermal absorption over a thicker epidermis can only darken.
    EXPECT_LT(reweight_white(w, 2, 50.0, 2.0).R, reweight_white(w, 0, 50.0, 2.0).R);
}

template <class F>
void expect_invalid(F&& f, const std::string& substring) {
    try {
        f();
        ADD_FAILURE() << "no exception; expected one mentioning " << substring;
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(substring), std::string::npos) << e.what();
    }
}

TEST(White, InvalidArgumentsThrow) {
    expect_invalid([] { trace_white(skin(), {}, 1.0, 10, 0, 0); }, "thickness_cm");
    expect_invalid([] { trace_white(skin(), {0.01, 0.005}, 1.0, 10, 0, 0); }, "thickness_cm[1]");
    expect_invalid([] { trace_white(skin(), {-0.01}, 1.0, 10, 0, 0); }, "non-decreasing");
    expect_invalid([] { trace_white(skin(), {0.01}, -1.0, 10, 0, 0); }, "mu_a_min_per_cm");
    expect_invalid([] { trace_white(skin(), {0.01}, 1.0, 0, 0, 0); }, "walks");
    expect_invalid([] { trace_white(skin(-5), {0.01}, 1.0, 10, 0, 0); }, "mu_s_per_cm = -5");
    expect_invalid([] { trace_white(skin(100, 1.0), {0.01}, 1.0, 10, 0, 0); }, "(-1, 1)");
    expect_invalid([] { simulate_analog(skin(), 0.01, NAN, 1.0, 10, 0, 0); }, "mu_a_epi_per_cm");
    expect_invalid([] { simulate_analog(skin(), -0.01, 1.0, 1.0, 10, 0, 0); }, "epi_thickness_cm");
    Medium bad = skin();
    bad.slab_thickness_cm = 0;
    expect_invalid([&] { simulate_analog(bad, 0.01, 1.0, 1.0, 10, 0, 0); }, "slab_thickness_cm");
    bad = skin();
    bad.n_inside = 0;
    expect_invalid([&] { simulate_analog(bad, 0.01, 1.0, 1.0, 10, 0, 0); }, "n_inside");
    for (double thr : {0.0, 1.0, double(NAN)}) {
        WalkLimits limits;
        limits.white_roulette_threshold = thr;
        expect_invalid([&] { trace_white(skin(), {0.01}, 1.0, 10, 0, 0, limits); }, "white_roulette_threshold");
    }
    const WhiteWalks w = trace_white(skin(), {0.01}, 1.0, 10, 0, 0);
    expect_invalid([&] { reweight_white(w, 1, 1.0, 1.0); }, "[0, 1)");
    expect_invalid([&] { reweight_white(w, 0, -1.0, 1.0); }, "mu_a_epi_per_cm");
}

}  // namespace
}  // namespace skinspace::mc
