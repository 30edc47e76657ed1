// The two estimators on real skin tones: 20 parameter sets drawn over the whole 5-D space
// (uniform in the table's warped axes), at 3 wavelengths, with both exits: 120 comparisons of
// simulate_tone(white) against simulate_tone(analog), independent seeds. Each difference is
// within kSigma combined standard errors and the chi^2 of all 120 z-scores lies between its
// 0.001 and 0.999 quantiles (too small would mean overestimated errors).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "physics/skin_optics.h"
#include "support/temp_dir.h"
#include "bake/simulate_tone.h"

namespace skinspace {
namespace {

constexpr double kSigma = 4.0;  // two-sided 6e-5 per comparison, < 1 % for any of 120
constexpr uint64_t kWalks = 3000;

double chi2_quantile(double dof, double z_normal) {  // Wilson-Hilferty, < 1e-3 relative here
    const double h = 2.0 / (9.0 * dof);
    return dof * std::pow(1.0 - h + z_normal * std::sqrt(h), 3.0);
}

TEST(WhiteVsAnalogTones, AgreeOverTheWholeSpaceAtThreeWavelengthsBothExits) {
    SkinOptics optics = load_skin_optics(testing::root() + "/config/model.toml");
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> u(0, 1);
    auto lerp = [&](double a, double b) { return a + (b - a) * u(rng); };
    const std::vector<double> wavelengths = {450, 600, 900};
    double chi2 = 0;
    int n = 0;
    for (int tone = 0; tone < 20; ++tone) {
        SkinParams p;
        p.melanin = std::pow(lerp(std::cbrt(0.001), 1.0), 3);
        p.eumelanin_ratio = lerp(0.001, 1);
        p.blood = std::pow(lerp(std::pow(0.001, 0.25), 1.0), 4);
        p.oxygenation = lerp(0.001, 1);
        p.thickness_um = std::pow(lerp(std::sqrt(10.0), std::sqrt(350.0)), 2);
        for (ExitBoundary exit : {ExitBoundary::IndexMatched, ExitBoundary::Fresnel}) {
            ToneSimulation w = simulate_tone(optics, p, wavelengths, kWalks, Estimator::White, exit, 100 + tone);
            ToneSimulation a = simulate_tone(optics, p, wavelengths, kWalks, Estimator::Analog, exit, 900 + tone);
            for (size_t i = 0; i < wavelengths.size(); ++i) {
                const mc::Estimate& ew = w.estimates[i];
                const mc::Estimate& ea = a.estimates[i];
                double sigma = std::hypot(ew.R_stderr, ea.R_stderr);
                ASSERT_GT(sigma, 0);
                double z = (ew.R - ea.R) / sigma;
                chi2 += z * z;
                ++n;
                EXPECT_LT(std::abs(z), kSigma)
                    << "tone " << tone << " (V_m " << p.melanin << ", phi " << p.eumelanin_ratio << ", V_b " << p.blood
                    << ", s " << p.oxygenation << ", t " << p.thickness_um << " um) at " << wavelengths[i]
                    << " nm, exit " << exit_boundary_name(exit) << ": white " << ew.R << " analog " << ea.R;
            }
        }
    }
    std::printf("[ figure   ] white vs analog: chi2 %.1f for %d comparisons\n", chi2, n);
    EXPECT_EQ(n, 120);
    EXPECT_LT(chi2, chi2_quantile(n, 3.0902));   // 0.999 quantile
    EXPECT_GT(chi2, chi2_quantile(n, -3.0902));  // 0.001 quantile
}

}  // namespace
}  // namespace skinspace
