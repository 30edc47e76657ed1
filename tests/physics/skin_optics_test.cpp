// Chromophore and layer values checked against hand computations from MODEL.md.
#include "physics/skin_optics.h"

#include <cmath>
#include <gtest/gtest.h>

#include "support/temp_dir.h"

namespace skinspace {
namespace {

constexpr double kRel = 1e-9;  // the same formula in double: only rounding differs
const double kLn10 = std::log(10.0);

class SkinOpticsTest : public ::testing::Test {
protected:
    SkinOptics optics = load_skin_optics(testing::root() + "/config/model.toml");
};

TEST_F(SkinOpticsTest, HaemoglobinAt420nmMatchesHandComputation) {
    // Prahl table: eps_HbO2(420) = 480360, eps_Hb(420) = 407560 cm^-1/M.
    double hbo2 = kLn10 * 480360.0 * 150.0 / 64500.0;  // = 2572.26 cm^-1
    EXPECT_NEAR(optics.oxyhemoglobin_per_cm(420), hbo2, kRel * hbo2);
    EXPECT_NEAR(hbo2, 2572.26, 0.01);
    double hb = kLn10 * 407560.0 * 150.0 / 64500.0;
    EXPECT_NEAR(optics.deoxyhemoglobin_per_cm(420), hb, kRel * hb);
    // Between table nodes (420, 422): linear interpolation of eps.
    double eps421 = 0.5 * (480360.0 + 431880.0);
    EXPECT_NEAR(optics.oxyhemoglobin_per_cm(421), kLn10 * eps421 * 150 / 64500, 1e-6);
}

TEST_F(SkinOpticsTest, MelaninAndBaselinePowerLaws) {
    for (double l : {380.0, 500.0, 700.0, 1000.0}) {
        EXPECT_NEAR(optics.eumelanin_per_cm(l), 6.6e11 * std::pow(l, -3.33), kRel * optics.eumelanin_per_cm(l)) << l;
        EXPECT_NEAR(optics.pheomelanin_per_cm(l), 2.9e15 * std::pow(l, -4.75), kRel * optics.pheomelanin_per_cm(l)) << l;
        EXPECT_NEAR(optics.baseline_per_cm(l), 7.84e8 * std::pow(l, -3.255), kRel * optics.baseline_per_cm(l)) << l;
    }
    EXPECT_NEAR(optics.eumelanin_per_cm(500), 6.6e11 / std::pow(500.0, 3.33), 1e-6);
    EXPECT_NEAR(optics.eumelanin_per_cm(500), 679.16, 0.01);  // 6.6e11 / e^(3.33 ln 500) by hand
}

TEST_F(SkinOpticsTest, BilirubinCaroteneAndTheir700nmCutoff) {
    EXPECT_NEAR(optics.bilirubin_per_cm(460), kLn10 * 53869 * 0.05 / 585, 1e-9);
    EXPECT_NEAR(optics.carotene_epidermis_per_cm(480), kLn10 * 110769 * 2.1e-4 / 537, 1e-12);
    EXPECT_NEAR(optics.carotene_dermis_per_cm(480), kLn10 * 110769 * 7.0e-5 / 537, 1e-12);
    EXPECT_EQ(optics.bilirubin_per_cm(702), 0.0);
    EXPECT_EQ(optics.carotene_epidermis_per_cm(750), 0.0);
}

TEST_F(SkinOpticsTest, WaterAt970nm) {
    EXPECT_NEAR(optics.water_per_cm(970.51), 0.7 * 0.453419, 1e-12);
}

TEST_F(SkinOpticsTest, LayerTotalsFollowMODELmd) {
    struct Case { SkinParams p; double l; };
    for (Case c : {Case{{0.05, 0.7, 0.02, 0.75, 100}, 420}, Case{{0.43, 0.78, 0.2, 0.9, 250}, 550},
                   Case{{0.001, 0.001, 0.001, 0.001, 10}, 700}, Case{{1, 1, 1, 1, 350}, 980},
                   Case{{0.2, 0.5, 0.1, 0.6, 50}, 460}}) {
        const SkinParams& p = c.p;
        double l = c.l;
        double eu = 6.6e11 * std::pow(l, -3.33), pheo = 2.9e15 * std::pow(l, -4.75);
        double base = 7.84e8 * std::pow(l, -3.255);
        double water = optics.water_per_cm(l);  // checked on its own below
        double car_e = optics.carotene_epidermis_per_cm(l), car_d = optics.carotene_dermis_per_cm(l);
        double epi = p.melanin * (p.eumelanin_ratio * eu + (1 - p.eumelanin_ratio) * pheo) +
                     (1 - p.melanin) * (car_e + base) + water;
        double derm = p.blood * ((1 - p.oxygenation) * optics.deoxyhemoglobin_per_cm(l) +
                                 p.oxygenation * optics.oxyhemoglobin_per_cm(l) +
                                 optics.bilirubin_per_cm(l) + car_d) +
                      (1 - p.blood) * base + water;
        EXPECT_NEAR(optics.mu_a_epidermis_per_cm(p, l), epi, 1e-9 * epi) << l;
        EXPECT_NEAR(optics.mu_a_dermis_per_cm(p, l), derm, 1e-9 * derm) << l;
    }
}

TEST_F(SkinOpticsTest, ScatteringAt500nm) {
    EXPECT_NEAR(optics.mu_s_reduced_per_cm(500), 36.4, 1e-12);
    EXPECT_NEAR(optics.g(500), 0.765, 1e-12);
    EXPECT_NEAR(optics.mu_s_per_cm(500), 36.4 / 0.235, 1e-9);  // 154.89 cm^-1
}

TEST_F(SkinOpticsTest, AbsorptionLawsHold) {
    // More melanin absorbs more in the visible; eumelanin falls with wavelength; all positive.
    for (double l = 380; l <= 1000; l += 2) {
        EXPECT_GT(optics.mu_a_epidermis_per_cm(0.3, 0.7, l), optics.mu_a_epidermis_per_cm(0.1, 0.7, l));
        EXPECT_GT(optics.mu_a_dermis_per_cm(0.001, 0.5, l), 0);
        EXPECT_GT(optics.mu_s_per_cm(l), 0);
        if (l > 380) EXPECT_LT(optics.eumelanin_per_cm(l), optics.eumelanin_per_cm(l - 2));
    }
    // Deoxy-haemoglobin absorbs more than oxy at 760 nm (its NIR band), less at 576 nm... oxy peak.
    EXPECT_GT(optics.deoxyhemoglobin_per_cm(760), optics.oxyhemoglobin_per_cm(760));
    EXPECT_GT(optics.oxyhemoglobin_per_cm(576), optics.deoxyhemoglobin_per_cm(576));
}

TEST_F(SkinOpticsTest, BadWavelengthsAndParametersAreRejected) {
    EXPECT_THROW(optics.check_wavelength(200), std::invalid_argument);
    EXPECT_THROW(optics.check_wavelength(1100), std::invalid_argument);
    EXPECT_NO_THROW(optics.check_wavelength(380));
    EXPECT_NO_THROW(optics.check_wavelength(1000));
    try {
        optics.check_params({1.5, 0.7, 0.02, 0.75, 100});
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("melanin = 1.5"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("[0.001, 1]"), std::string::npos) << e.what();
    }
    EXPECT_THROW(optics.check_params({0.1, 0.7, 0.02, 0.75, 5}), std::invalid_argument);
}

}  // namespace
}  // namespace skinspace
