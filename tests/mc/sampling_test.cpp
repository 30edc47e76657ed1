// Laws of the sampling primitives (src/mc/sampling.h) and of the RNG (src/mc/rng.h).
#include "mc/sampling.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "mc/rng.h"

namespace skinspace::mc {
namespace {

// Statistical checks pass within this many standard errors: a 5-sigma two-sided excursion has
// probability 6e-7 per check, so with fixed seeds a failure means a wrong law, not bad luck.
constexpr double kSigma = 5.0;

TEST(Rng, StreamsAndBatchesDiffer) {
    std::set<uint64_t> first;
    for (uint64_t stream = 0; stream < 4; ++stream)
        for (uint64_t batch = 0; batch < 64; ++batch) first.insert(Rng(7, stream, batch).next_u64());
    EXPECT_EQ(first.size(), 4u * 64u);
    EXPECT_EQ(Rng(7, 1, 2).next_u64(), Rng(7, 1, 2).next_u64());
}

TEST(Rng, UniformMeanAndRange) {
    Rng rng(1, 0, 0);
    const int n = 1'000'000;
    double sum = 0;
    for (int i = 0; i < n; ++i) {
        const double u = rng.uniform();
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
        sum += u;
    }
    const double stderr_mean = std::sqrt(1.0 / 12.0 / n);
    EXPECT_NEAR(sum / n, 0.5, kSigma * stderr_mean);
}

TEST(HenyeyGreenstein, MeanCosineEqualsG) {
    for (double g : {-0.5, 0.0, 0.3, 0.75, 0.9, 0.99}) {
        Rng rng(11, 0, 0);
        const int n = 400'000;
        double sum = 0, sum_sqr = 0;
        for (int i = 0; i < n; ++i) {
            const double c = sample_hg_cos_theta(g, rng.uniform());
            ASSERT_GE(c, -1.0);
            ASSERT_LE(c, 1.0);
            sum += c;
            sum_sqr += c * c;
        }
        const double mean = sum / n;
        const double stderr_mean = std::sqrt((sum_sqr / n - mean * mean) / n);
        EXPECT_NEAR(mean, g, kSigma * stderr_mean) << "g = " << g;
    }
}

// The sampled law must be the HG density: the sample's second moment of cos(theta) is
// (1 + 2 g^2)/3 for HG (Legendre coefficient chi_2 = g^2).
TEST(HenyeyGreenstein, SecondMomentMatchesPhaseFunction) {
    for (double g : {0.0, 0.5, 0.85}) {
        Rng rng(12, 0, 0);
        const int n = 400'000;
        double s2 = 0, s4 = 0;
        for (int i = 0; i < n; ++i) {
            const double c = sample_hg_cos_theta(g, rng.uniform());
            s2 += c * c;
            s4 += c * c * c * c;
        }
        const double m2 = s2 / n;
        const double stderr_m2 = std::sqrt((s4 / n - m2 * m2) / n);
        EXPECT_NEAR(m2, (1.0 + 2.0 * g * g) / 3.0, kSigma * stderr_m2) << "g = " << g;
    }
}

// Integral over the sphere of the phase function is 1 (2 pi * int_{-1}^{1} p dmu), and the
// isotropic value is 1/(4 pi). Midpoint rule on a fine grid; the integrand is smooth for
// |g| <= 0.9 so 2e5 intervals give ~1e-9 accuracy.
TEST(HenyeyGreenstein, PhaseFunctionNormalised) {
    EXPECT_DOUBLE_EQ(hg_phase(0.0, 0.3), 1.0 / (4.0 * kPi));
    for (double g : {-0.6, 0.0, 0.5, 0.9}) {
        const int n = 200'000;
        double integral = 0, mean_cos = 0;
        for (int i = 0; i < n; ++i) {
            const double mu = -1.0 + (i + 0.5) * 2.0 / n;
            integral += hg_phase(g, mu) * 2.0 / n;
            mean_cos += mu * hg_phase(g, mu) * 2.0 / n;
        }
        EXPECT_NEAR(2.0 * kPi * integral, 1.0, 1e-6) << "g = " << g;
        EXPECT_NEAR(2.0 * kPi * mean_cos, g, 1e-6) << "g = " << g;
    }
}

// The sampler's CDF equals the integral of the density: P(cos <= c) = 2 pi int_{-1}^{c} p.
TEST(HenyeyGreenstein, SamplerInvertsCdf) {
    const double g = 0.8;
    for (double u : {0.1, 0.5, 0.9}) {
        const double c = sample_hg_cos_theta(g, u);
        const int n = 200'000;
        double cdf = 0;
        for (int i = 0; i < n; ++i) {
            const double mu = -1.0 + (i + 0.5) * (c + 1.0) / n;
            cdf += 2.0 * kPi * hg_phase(g, mu) * (c + 1.0) / n;
        }
        EXPECT_NEAR(cdf, u, 1e-6) << "u = " << u;
    }
}

// The walk loops' fast forms agree with the reference forms.
TEST(HenyeyGreenstein, PrecomputedSamplerMatchesReference) {
    for (double g : {-0.7, 0.0, 1e-7, 0.5, 0.91, 0.99}) {
        const HgSampler hg(g);
        for (int i = 0; i <= 1000; ++i) {
            const double u = i / 1000.0 * (1.0 - 1e-12);
            ASSERT_NEAR(hg(u), sample_hg_cos_theta(g, u), 1e-12) << "g = " << g << " u = " << u;
        }
    }
}

TEST(Azimuth, CosPiMatchesStdCos) {
    double max_error = 0;
    for (int i = 0; i <= 100'000; ++i) {
        const double u = i / 100'000.0;
        max_error = std::max(max_error, std::abs(cos_pi(u) - std::cos(kPi * u)));
    }
    EXPECT_LT(max_error, 1e-15);
}

TEST(Rotation, KeepsUnitLengthAndAngle) {
    Rng rng(3, 0, 0);
    for (int i = 0; i < 1000; ++i) {
        const Direction d = sample_cosine_inward(rng.uniform(), rng.uniform());
        const double c = 2.0 * rng.uniform() - 1.0;
        const double phi = 2.0 * kPi * rng.uniform();
        const Direction e = rotate_direction(d, c, phi);
        EXPECT_NEAR(e.x * e.x + e.y * e.y + e.z * e.z, 1.0, 1e-12);
        EXPECT_NEAR(d.x * e.x + d.y * e.y + d.z * e.z, c, 1e-12);
        // The depth-only update used by the walks gives the same z component.
        EXPECT_NEAR(scatter_uz(d.z, c, std::cos(phi)), e.z, 1e-12);
    }
    const Direction down = rotate_direction({0, 0, 1}, 0.5, 1.0);
    EXPECT_NEAR(down.z, 0.5, 1e-15);
}

TEST(CosineLaunch, MeanCosineIsTwoThirds) {
    Rng rng(5, 0, 0);
    const int n = 400'000;
    double sum = 0, sum_sqr = 0;
    for (int i = 0; i < n; ++i) {
        const double z = sample_cosine_inward(rng.uniform(), rng.uniform()).z;
        ASSERT_GE(z, 0.0);
        sum += z;
        sum_sqr += z * z;
    }
    const double mean = sum / n;
    EXPECT_NEAR(mean, 2.0 / 3.0, kSigma * std::sqrt((sum_sqr / n - mean * mean) / n));
    EXPECT_NEAR(sum_sqr / n, 0.5, 0.01);
}

TEST(Fresnel, NormalIncidence) {
    for (double n : {1.33, 1.4, 1.5}) {
        const double expected = std::pow((n - 1.0) / (n + 1.0), 2);
        EXPECT_NEAR(fresnel_reflectance(n, 1.0, 1.0), expected, 1e-15) << "n = " << n;
        EXPECT_NEAR(fresnel_reflectance(1.0, n, 1.0), expected, 1e-15) << "n = " << n;
    }
    EXPECT_EQ(fresnel_reflectance(1.4, 1.4, 0.3), 0.0);
}

TEST(Fresnel, TotalInternalReflectionBeyondCriticalAngle) {
    const double n = 1.4;
    const double cos_critical = std::sqrt(1.0 - 1.0 / (n * n));
    EXPECT_EQ(fresnel_reflectance(n, 1.0, cos_critical * 0.999), 1.0);
    EXPECT_EQ(fresnel_reflectance(n, 1.0, 0.0), 1.0);
    EXPECT_LT(fresnel_reflectance(n, 1.0, cos_critical * 1.01), 1.0);
    // Grazing from outside reflects fully, and reflectance grows monotonically with angle.
    EXPECT_NEAR(fresnel_reflectance(1.0, n, 0.0), 1.0, 1e-12);
    double previous = 0;
    for (double c = 1.0; c > cos_critical; c -= 0.01) {
        const double r = fresnel_reflectance(n, 1.0, c);
        EXPECT_GE(r, previous - 1e-15) << "cos_i = " << c;
        previous = r;
    }
}

}  // namespace
}  // namespace skinspace::mc
