// Exposure (inverse/exposure.h): the --exposure parser, the gain rule on known histograms, and
// the gamut ceiling against its two laws: a gain moves max_gain by exactly its inverse, and the
// ceiling agrees with the inverse's own in-gamut flag to within the lattice's resolution.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>

#include "inverse/cache_fixture.h"
#include "inverse/exposure.h"

namespace skinspace {
namespace {

TEST(ParseExposure, AcceptsAutoAndPositiveGains) {
    EXPECT_TRUE(parse_exposure("auto").automatic);
    const ExposureChoice c = parse_exposure("0.8");
    EXPECT_FALSE(c.automatic);
    EXPECT_DOUBLE_EQ(c.gain, 0.8);
    EXPECT_DOUBLE_EQ(parse_exposure("1.25").gain, 1.25);
}

TEST(ParseExposure, RefusesWithTheValueAndTheRange) {
    for (const char* bad : {"0", "-1", "nan", "inf", "abc", "0.8x", "", "1e9"}) {
        try {
            parse_exposure(bad);
            ADD_FAILURE() << "accepted '" << bad << "'";
        } catch (const std::invalid_argument& e) {
            const std::string m = e.what();
            EXPECT_NE(m.find(std::string("'") + bad + "'"), std::string::npos) << m;
            EXPECT_NE(m.find("auto"), std::string::npos) << "says what to give: " << m;
        }
    }
}

TEST(ExposureHistogram, GainPutsTheStatedShareInside) {
    // 1000 pixels: 990 with room to spare (k_max 2), 10 too bright by 2x (k_max 0.5).
    ExposureHistogram h;
    for (int i = 0; i < 990; ++i) h.add(2.0f);
    for (int i = 0; i < 10; ++i) h.add(0.5f);
    EXPECT_NEAR(h.share_inside(1.0), 0.99, 1e-12);
    // 10 outside > 0.5 % allowed: the gain must bring them in, to within a bin (0.1 %).
    ASSERT_TRUE(h.auto_gain().has_value());
    EXPECT_NEAR(*h.auto_gain(), 0.5, 0.5 * 1e-3);
    EXPECT_GE(h.share_inside(*h.auto_gain()), kAutoInGamutShare);
    // 4 of 1000 outside is within the 0.5 %: no correction, and never a brightening.
    ExposureHistogram g;
    for (int i = 0; i < 996; ++i) g.add(2.0f);
    for (int i = 0; i < 4; ++i) g.add(0.5f);
    EXPECT_DOUBLE_EQ(*g.auto_gain(), 1.0);
}

TEST(ExposureHistogram, UndefinedWithoutReachablePixels) {
    ExposureHistogram h;
    EXPECT_FALSE(h.auto_gain().has_value());
    for (int i = 0; i < 5; ++i) h.add(std::nanf(""));
    EXPECT_FALSE(h.auto_gain().has_value());
    EXPECT_EQ(h.unreachable(), 5u);
    EXPECT_EQ(exposure_warning(h), "");
}

TEST(ExposureHistogram, WarnsWhenMuchOfTheSkinIsOutside) {
    ExposureHistogram h;
    for (int i = 0; i < 90; ++i) h.add(1.5f);
    for (int i = 0; i < 10; ++i) h.add(0.8f);
    const std::string w = exposure_warning(h);
    EXPECT_NE(w.find("10.0 %"), std::string::npos) << w;
    EXPECT_NE(w.find("--exposure auto"), std::string::npos) << w;
    ExposureHistogram fine;
    for (int i = 0; i < 100; ++i) fine.add(1.5f);
    EXPECT_EQ(exposure_warning(fine), "");
}

// One test (one build of the test cache per process): bad colours, the gain law, the inverse.
TEST(GamutCeiling, LawsOnTheTestCache) {
    const RgbCache& cache = testing::test_cache();
    const InverseMap& inverse = testing::test_inverse();
    const GamutCeiling ceiling(cache, inverse.options().in_gamut_de00);
    const ForwardMap& f = inverse.forward();

    // Bad colours have no ceiling; hues the model does not make have none, or one only far down
    // (near black CIEDE2000 tolerates any hue), which the histogram counts as unreachable.
    const float zero[3] = {0, 0.2f, 0.1f}, neg[3] = {-1, 0.2f, 0.1f}, nan[3] = {std::nanf(""), 0.2f, 0.1f};
    for (const float* c : {zero, neg, nan}) EXPECT_TRUE(std::isnan(ceiling.max_gain(c)));
    // (Not grey: dark grey is within the in-gamut 1 dE00 of dark skin on the small table.)
    const float green[3] = {0.05f, 0.6f, 0.05f}, blue[3] = {0.05f, 0.08f, 0.6f};
    for (const float* c : {green, blue}) {
        const float k = ceiling.max_gain(c);
        EXPECT_TRUE(std::isnan(k) || k < kMinAutoGain) << c[0] << "," << c[1] << "," << c[2] << ": " << k;
        ExposureHistogram h;
        h.add(k);
        EXPECT_EQ(h.unreachable(), 1u);
    }

    // A gain k moves the colour's log brightness by ln k and leaves its chromaticity:
    // max_gain(k c) = max_gain(c) / k exactly (up to float rounding of the logarithms).
    std::mt19937_64 rng(11);
    int checked = 0;
    for (int i = 0; i < 50; ++i) {
        const Eigen::Vector3d c = f.color(testing::random_typical(rng)).rgb_linear;
        const float rgb[3] = {float(c[0]), float(c[1]), float(c[2])};
        const float k0 = ceiling.max_gain(rgb);
        if (!std::isfinite(k0)) continue;
        for (float k : {0.5f, 0.8f, 1.25f}) {
            const float s[3] = {k * rgb[0], k * rgb[1], k * rgb[2]};
            EXPECT_NEAR(ceiling.max_gain(s), k0 / k, 1e-5 * k0 / k) << "tone " << i << " gain " << k;
        }
        ++checked;
    }
    EXPECT_GE(checked, 45) << "typical tones have a ceiling";

    // Against the inverse itself: a typical tone scaled a little below its ceiling is explained
    // (in gamut); scaled a little above, it is not. "A little" is two lattice steps in w: the
    // ceiling is interpolated between lattice points, so it is off by less than one step.
    const double margin = std::exp(2.0 * cache.lattice_step(0));
    int below_in = 0, above_out = 0, n = 0;
    for (int i = 0; i < 40; ++i) {
        const Eigen::Vector3d c = f.color(testing::random_typical(rng)).rgb_linear;
        const float rgb[3] = {float(c[0]), float(c[1]), float(c[2])};
        const double k = ceiling.max_gain(rgb);
        if (!std::isfinite(k)) continue;
        ++n;
        below_in += inverse.invert(c * (k / margin)).in_gamut ? 1 : 0;
        above_out += inverse.invert(c * (k * margin)).in_gamut ? 0 : 1;
    }
    ASSERT_GE(n, 35);
    // The in-gamut rule is a threshold on the fit's residual, and the fit from the kNN start can
    // land in another basin than the cache's; one tone in ten is allowed for that.
    EXPECT_GE(below_in, n * 9 / 10) << "of " << n;
    EXPECT_GE(above_out, n * 9 / 10) << "of " << n;
}

}  // namespace
}  // namespace skinspace
