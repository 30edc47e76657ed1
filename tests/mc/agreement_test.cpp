// White Monte Carlo (src/mc/white.h) against the analog estimator (src/mc/analog.h): the two
// estimate the same reflectance, so for every tone they must agree within their combined
// standard error. 21 tones (mu_a,epi, mu_a,derm, thickness) spread over skin-like values
// (mu_a 0.3-300 /cm, t 10-350 um) at 3 scattering settings ("wavelengths"), each with both
// exits: 42 comparisons. Each tone uses independent walks for the two estimators (different
// streams) and its own white trace, so the 42 z-scores are independent standard normals and
// their sum of squares is chi^2 with 42 degrees of freedom.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "mc/analog.h"
#include "mc/white.h"

namespace skinspace::mc {
namespace {

// Each comparison within 4 combined standard errors (two-sided probability 6e-5 each, 3e-3
// for any of 42), and the chi^2 of all of them below its 0.999 quantile and above its 0.001
// quantile (too small would mean overestimated errors).
constexpr double kSigma = 4.0;
constexpr double kChi2PLow = 0.001, kChi2PHigh = 0.999;
constexpr uint64_t kWalks = 8'000;

struct Scattering {
    double mu_s, g;
};
struct Tone {
    double mu_a_epi, mu_a_derm, thickness_cm;
};

const Scattering kScattering[] = {{100, 0.75}, {220, 0.84}, {400, 0.9}};
const Tone kTones[] = {
    {0.5, 0.3, 50e-4},  {5, 1, 100e-4},   {30, 2, 150e-4}, {300, 5, 60e-4},
    {100, 20, 10e-4},   {2, 50, 250e-4},  {10, 300, 350e-4},
};

// Chi-square quantile by the Wilson-Hilferty cube approximation (relative error < 1e-3 at
// 42 degrees of freedom, far below what the check needs).
double chi2_quantile(double dof, double z_normal) {
    const double h = 2.0 / (9.0 * dof);
    return dof * std::pow(1.0 - h + z_normal * std::sqrt(h), 3.0);
}

TEST(WhiteVsAnalog, AgreeForSkinLikeTonesBothExits) {
    double chi2 = 0;
    int comparisons = 0;
    uint64_t stream = 1000;
    for (const Scattering& sc : kScattering) {
        for (Boundary boundary : {Boundary::IndexMatched, Boundary::Fresnel}) {
            Medium m;
            m.mu_s_per_cm = sc.mu_s;
            m.g = sc.g;
            m.boundary = boundary;
            for (const Tone& tone : kTones) {
                // The tone's thickness sits inside a list of several, as in the bake.
                std::vector<double> t = {10e-4, tone.thickness_cm, 200e-4, 350e-4};
                std::sort(t.begin(), t.end());
                const size_t k = static_cast<size_t>(
                    std::lower_bound(t.begin(), t.end(), tone.thickness_cm) - t.begin());
                // Every other tone is reweighted with a roulette bound below its own minimum.
                const double mu_a_min = std::min(tone.mu_a_epi, tone.mu_a_derm) *
                                        (comparisons % 2 == 0 ? 1.0 : 0.5);
                const Estimate a = simulate_analog(m, tone.thickness_cm, tone.mu_a_epi,
                                                   tone.mu_a_derm, kWalks, 7, stream++);
                const WhiteWalks ww = trace_white(m, t, mu_a_min, kWalks, 7, stream++);
                const Estimate w = reweight_white(ww, k, tone.mu_a_epi, tone.mu_a_derm);
                const double sigma = std::hypot(a.R_stderr, w.R_stderr);
                ASSERT_GT(sigma, 0.0);
                const double z = (w.R - a.R) / sigma;
                chi2 += z * z;
                ++comparisons;
                EXPECT_LT(std::abs(z), kSigma)
                    << "mu_s " << sc.mu_s << " g " << sc.g << " fresnel "
                    << (boundary == Boundary::Fresnel) << " mu_a_epi " << tone.mu_a_epi
                    << " mu_a_derm " << tone.mu_a_derm << " t " << tone.thickness_cm
                    << ": analog " << a.R << " +- " << a.R_stderr << ", white " << w.R << " +- "
                    << w.R_stderr;
                EXPECT_EQ(ww.walks_capped, 0u);
                EXPECT_EQ(a.walks_capped, 0u);
            }
        }
    }
    const double lo = chi2_quantile(comparisons, -3.090232), hi = chi2_quantile(comparisons, 3.090232);
    std::printf("  white vs analog: chi2 = %.2f over %d comparisons (accept [%.1f, %.1f], p %g-%g)\n",
                chi2, comparisons, lo, hi, kChi2PLow, kChi2PHigh);
    EXPECT_GE(comparisons, 40);
    EXPECT_LT(chi2, hi);
    EXPECT_GT(chi2, lo);
}

}  // namespace
}  // namespace skinspace::mc
