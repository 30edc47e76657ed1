// skin_prior_from_fits (calibrate/skin_prior_fit.h): the stated rule, checked on fits whose
// percentiles are known exactly.
#include "calibrate/skin_prior_fit.h"

#include <gtest/gtest.h>

#include "physics/skin_params.h"

namespace skinspace {
namespace {

// 101 fits with axis values evenly spaced, so p5 / p50 / p95 are the 6th / 51st / 96th values.
std::vector<SpectrumParams> even_fits() {
    std::vector<SpectrumParams> v;
    for (int i = 0; i <= 100; ++i) {
        const double t = i / 100.0;
        v.push_back({0.01 + 0.05 * t, 0.001, 0.005 + 0.03 * t, 0.2 + 0.6 * t, 80 + 60 * t, 0.75 + 0.2 * t});
    }
    return v;
}

TEST(SkinPriorFit, BoxIsTheFitsP5ToP95WithTheirMedianAndMelaninKeepsTheTypicalRange) {
    const ModelConfig ranges;  // MODEL.md's ranges (the defaults)
    const SkinPrior p = skin_prior_from_fits(even_fits(), ranges, "src");
    EXPECT_EQ(p.source, "src");
    EXPECT_DOUBLE_EQ(p.min[0], kTypicalSkinMin[0]);
    EXPECT_DOUBLE_EQ(p.max[0], kTypicalSkinMax[0]);
    EXPECT_NEAR(p.min[2], 0.005 + 0.03 * 0.05, 1e-12);
    EXPECT_NEAR(p.max[2], 0.005 + 0.03 * 0.95, 1e-12);
    EXPECT_NEAR(p.center[3], 0.2 + 0.6 * 0.5, 1e-12);
    EXPECT_NEAR(p.min[4], 80 + 60 * 0.05, 1e-9);
    EXPECT_NEAR(p.occlusion_min, 0.75 + 0.2 * 0.05, 1e-12);
    EXPECT_NEAR(p.occlusion_center, 0.85, 1e-12);
    EXPECT_EQ(p.unoccluded_fraction, 0) << "no fit at o = 1";
    // Every eumelanin fit on the range's lower bound: widened to 2 % of the range, inside it.
    EXPECT_DOUBLE_EQ(p.min[1], ranges.eumelanin_ratio.min);
    EXPECT_NEAR(p.max[1] - p.min[1], 0.02 * (ranges.eumelanin_ratio.max - ranges.eumelanin_ratio.min), 1e-12);
    EXPECT_GE(p.center[1], p.min[1]);
    EXPECT_LE(p.center[1], p.max[1]);
    // What it writes is a valid section.
    EXPECT_TRUE(skin_prior_of_model_text(skin_prior_toml(p), "fit").has_value());
}

TEST(SkinPriorFit, FitsAtOneGiveTheUnoccludedShareAndNoFitsAreRefused) {
    std::vector<SpectrumParams> v = even_fits();
    for (size_t i = 0; i < 20; ++i) v[i][5] = 1.0;
    EXPECT_NEAR(skin_prior_from_fits(v, ModelConfig{}, "").unoccluded_fraction, 20.0 / 101.0, 1e-12);
    EXPECT_THROW(skin_prior_from_fits({}, ModelConfig{}, ""), std::invalid_argument);
}

}  // namespace
}  // namespace skinspace
