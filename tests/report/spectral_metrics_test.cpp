// Tests for src/report/spectral_metrics.cpp: the formulas on hand-computed cases.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "report/spectral_metrics.h"

namespace {

using skinspace::LinearResampler;
using skinspace::quantile;
using skinspace::special_metamerism_index;
using skinspace::spectral_metrics;

constexpr double kExact = 1e-12;  // closed-form cases, rounding only

TEST(SpectralMetrics, HandComputedRmsGfcAngle) {
    // m = (1, 0), r = (1, 1): RMS = sqrt((0 + 1) / 2), cos = 1 / sqrt(2) -> 45 degrees.
    const auto s = spectral_metrics({1, 0, 5}, {1, 1, -3}, {true, true, false});
    EXPECT_EQ(s.bands, 2u);
    EXPECT_NEAR(s.rms, std::sqrt(0.5), kExact);
    EXPECT_NEAR(s.gfc, 1 / std::sqrt(2.0), kExact);
    EXPECT_NEAR(s.angle_deg, 45.0, 1e-10);
}

TEST(SpectralMetrics, ScaledSpectrumHasUnitGfcAndZeroAngle) {
    const std::vector<double> m = {0.1, 0.2, 0.4, 0.5}, r = {0.05, 0.1, 0.2, 0.25};
    const auto s = spectral_metrics(m, r, std::vector<bool>(4, true));
    EXPECT_NEAR(s.gfc, 1.0, kExact);
    EXPECT_NEAR(s.angle_deg, 0.0, 1e-6);  // acos near 1 loses half the digits
    EXPECT_NEAR(s.rms, std::sqrt((0.05 * 0.05 + 0.1 * 0.1 + 0.2 * 0.2 + 0.25 * 0.25) / 4), kExact);
}

TEST(SpectralMetrics, EmptyOrZeroGivesNan) {
    const auto none = spectral_metrics({1, 2}, {1, 2}, {false, false});
    EXPECT_TRUE(std::isnan(none.rms));
    const auto zero = spectral_metrics({0, 0}, {1, 2}, {true, true});
    EXPECT_NEAR(zero.rms, std::sqrt(2.5), kExact);
    EXPECT_TRUE(std::isnan(zero.gfc));
    EXPECT_THROW(spectral_metrics({1}, {1, 2}, {true}), std::invalid_argument);
}

TEST(SpecialMetamerismIndex, ZeroForIdenticalAndForPairsDifferingByAComponentScale) {
    const Eigen::Vector3d white(0.9, 1.0, 0.4);
    const Eigen::Vector3d a_ref(0.3, 0.28, 0.2), a_test(0.35, 0.3, 0.1);
    EXPECT_NEAR(special_metamerism_index(a_ref, a_ref, a_test, a_test, white), 0.0, kExact);
    // Specimen 2 = specimen 1 scaled per component under both lights: the multiplicative
    // correction removes it exactly.
    const Eigen::Vector3d k(1.1, 0.9, 1.2);
    EXPECT_NEAR(special_metamerism_index(a_ref, a_ref.cwiseProduct(k), a_test, a_test.cwiseProduct(k), white), 0.0,
                1e-10);
}

TEST(SpecialMetamerismIndex, ExactMatchUnderReferenceIsPlainDe00UnderTest) {
    const Eigen::Vector3d white(0.9, 1.0, 0.4);
    const Eigen::Vector3d ref(0.3, 0.28, 0.2), t1(0.35, 0.3, 0.1), t2(0.33, 0.31, 0.12);
    const double plain = skinspace::ciede2000(skinspace::xyz_to_lab(t1, white), skinspace::xyz_to_lab(t2, white));
    EXPECT_NEAR(special_metamerism_index(ref, ref, t1, t2, white), plain, kExact);
    EXPECT_GT(plain, 1.0);
}

TEST(LinearResampler, InterpolatesAndRefusesOutsideTheGrid) {
    const LinearResampler r({400, 500, 600}, {400, 450, 575, 600});
    const std::vector<double> out = r.apply(std::vector<double>{1, 3, 7});
    ASSERT_EQ(out.size(), 4u);
    EXPECT_NEAR(out[0], 1, kExact);
    EXPECT_NEAR(out[1], 2, kExact);
    EXPECT_NEAR(out[2], 6, kExact);
    EXPECT_NEAR(out[3], 7, kExact);
    try {
        LinearResampler({400, 500}, {399});
        FAIL() << "399 nm accepted";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("399 nm is outside the grid 400-500 nm"), std::string::npos) << e.what();
    }
}

TEST(Quantile, MatchesNumpyLinearDefault) {
    // numpy.quantile([3, 1, 4, 1, 5], [0.5, 0.95]) = [3.0, 4.8]
    EXPECT_NEAR(quantile({3, 1, 4, 1, 5}, 0.5), 3.0, kExact);
    EXPECT_NEAR(quantile({3, 1, 4, 1, 5}, 0.95), 4.8, kExact);
    EXPECT_NEAR(quantile({NAN, 2.0}, 0.5), 2.0, kExact);
    EXPECT_TRUE(std::isnan(quantile({}, 0.5)));
}

}  // namespace
