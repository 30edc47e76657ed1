// PosteriorStart on the small test table: the lattice's posterior mean against an independent
// importance-sampling estimate, determinism over thread counts, the o = 1 point mass, and
// colours without an estimate.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <random>

#include "forward/maps_fixture.h"
#include "inverse/posterior_start.h"

namespace skinspace {
namespace {

const ForwardMap& forward_map() {
    static const ForwardMap f(testing::maps_table());
    return f;
}

// Independent path: the posterior mean of (u, ln o) given a colour, by importance sampling of
// fresh prior draws (another generator and seed), each weighted by a Gaussian kernel on its
// chromaticity distance to the colour and by the o prior at its implied o (uniform in
// [o_min, 1]: density o in ln o, zero outside). Also returns the effective sample count.
struct Brute {
    FitVector mean = FitVector::Zero(), sd = FitVector::Zero();
    double n_eff = 0;
};
Brute brute_force_posterior(const ForwardMap& f, const FitPrior& prior, const Eigen::Vector3d& rgb, double o_min,
                            size_t draws, double kernel_sigma) {
    std::mt19937 rng(4242);  // not the lattice's generator
    std::uniform_real_distribution<double> U(0, 1);
    std::array<double, kParamCount> lo, hi;
    for (int d = 0; d < kParamCount; ++d) {
        Warp w = f.table().grid.axes[d].warp;
        lo[d] = std::clamp(warp_forward(w, prior.typical_min[d]), f.u_min(d), f.u_max(d));
        hi[d] = std::clamp(warp_forward(w, prior.typical_max[d]), lo[d], f.u_max(d));
    }
    const Eigen::Vector3d q = rgb.array().log().matrix();
    const double qc1 = q[0] - q[1], qc2 = q[1] - q[2], qm = q.mean();
    double sw = 0, sw2 = 0;
    FitVector s1 = FitVector::Zero(), s2 = FitVector::Zero();
    for (size_t i = 0; i < draws; ++i) {
        WarpedParams u;
        for (int d = 0; d < kParamCount; ++d) u[d] = lo[d] + (hi[d] - lo[d]) * U(rng);
        const Eigen::Vector3d l = f.color(f.from_warped(u)).rgb_linear.array().log().matrix();
        const double ln_o = qm - l.mean();
        if (ln_o < std::log(o_min) || ln_o > 0) continue;
        const double dc1 = l[0] - l[1] - qc1, dc2 = l[1] - l[2] - qc2;
        const double w = std::exp(ln_o) * std::exp(-0.5 * (dc1 * dc1 + dc2 * dc2) / (kernel_sigma * kernel_sigma));
        FitVector x;
        for (int d = 0; d < kParamCount; ++d) x[d] = u[d];
        x[kParamCount] = ln_o;
        s1 += w * x;
        s2 += w * x.cwiseProduct(x);
        sw += w;
        sw2 += w * w;
    }
    Brute b;
    if (sw <= 0) return b;
    b.mean = s1 / sw;
    b.sd = (s2 / sw - b.mean.cwiseProduct(b.mean)).cwiseMax(0.0).cwiseSqrt();
    b.n_eff = sw * sw / sw2;
    return b;
}

TEST(PosteriorStart, MeanMatchesAnIndependentImportanceSamplingEstimate) {
    const ForwardMap& f = forward_map();
    FitPrior prior;
    PosteriorOptions o;
    o.unoccluded_fraction = 0;  // the uniform o prior, which the independent path samples
    const PosteriorStart ps(f, prior, o);
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> O(0.45, 0.95);
    int compared = 0;
    for (int t = 0; t < 12; ++t) {
        const Eigen::Vector3d rgb = O(rng) * f.color(testing::random_typical(rng)).rgb_linear;
        FitVector x, sd;
        ASSERT_TRUE(ps.estimate(rgb, x, &sd)) << "typical skin has an estimate: " << rgb.transpose();
        // Kernel ~ the lattice's own smoothing (1.5 cells of ~0.01 in chromaticity).
        const Brute b = brute_force_posterior(f, prior, rgb, o.occlusion_min, 200000, 0.015);
        ASSERT_GT(b.n_eff, 50) << "too few independent draws near " << rgb.transpose();
        for (int d = 0; d < kFitDims; ++d) {
            // Statistical tolerance: 4 standard errors of the independent estimate, plus the
            // difference of the two smoothings (0.15 of the posterior spread: the lattice
            // kernel is anisotropic and bins the brightness, the brute force is neither).
            const double tol = 4 * b.sd[d] / std::sqrt(b.n_eff) + 0.15 * b.sd[d];
            EXPECT_NEAR(x[d], b.mean[d], tol) << "coordinate " << d << ", colour " << rgb.transpose();
            // The spread agrees within 20 % (measured within 10 %; a second moment is noisier,
            // and both smoothings widen it).
            EXPECT_NEAR(sd[d], b.sd[d], 0.2 * b.sd[d] + 1e-3) << "spread of coordinate " << d;
        }
        ++compared;
    }
    EXPECT_EQ(compared, 12);
}

TEST(PosteriorStart, LatticeDoesNotDependOnTheThreadCount) {
    const ForwardMap& f = forward_map();
    PosteriorOptions o;
    o.samples = 1 << 15;
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const PosteriorStart one(f, FitPrior{}, o);
    omp_set_num_threads(2);
    const PosteriorStart two(f, FitPrior{}, o);
    omp_set_num_threads(saved);
    std::mt19937_64 rng(3);
    for (int t = 0; t < 50; ++t) {
        const Eigen::Vector3d rgb = 0.8 * f.color(testing::random_typical(rng)).rgb_linear;
        FitVector a = FitVector::Zero(), b = FitVector::Zero();
        EXPECT_EQ(one.estimate(rgb, a), two.estimate(rgb, b));
        EXPECT_EQ(a, b) << rgb.transpose();
    }
}

TEST(PosteriorStart, PointMassAtOneFavoursUnoccludedReadings) {
    const ForwardMap& f = forward_map();
    PosteriorOptions none, half;
    none.unoccluded_fraction = 0;
    half.unoccluded_fraction = 0.5;
    const PosteriorStart p0(f, FitPrior{}, none), p5(f, FitPrior{}, half);
    std::mt19937_64 rng(5);
    double err0 = 0, err5 = 0;
    int n = 0;
    for (int t = 0; t < 100; ++t) {
        const Eigen::Vector3d rgb = f.color(testing::random_typical(rng)).rgb_linear;  // o = 1
        FitVector a, b;
        if (!p0.estimate(rgb, a) || !p5.estimate(rgb, b)) continue;
        EXPECT_GE(b[kParamCount], a[kParamCount] - 1e-9) << "more prior mass at o = 1 lowers no o estimate";
        err0 += 1 - std::exp(a[kParamCount]);
        err5 += 1 - std::exp(b[kParamCount]);
        ++n;
    }
    ASSERT_GT(n, 80);
    EXPECT_LT(err5, 0.7 * err0) << "mean 1 - o: " << err0 / n << " without, " << err5 / n << " with the point mass";
}

TEST(PosteriorStart, ColoursWithoutAnExplanationGetNoEstimate) {
    const PosteriorStart ps(forward_map(), FitPrior{}, PosteriorOptions{});
    FitVector x = FitVector::Constant(7);
    for (const Eigen::Vector3d& rgb :
         {Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(-0.1, 0.2, 0.2),
          Eigen::Vector3d(NAN, 0.2, 0.2), Eigen::Vector3d(INFINITY, 0.2, 0.2), Eigen::Vector3d(0.1, 0.5, 0.1),
          Eigen::Vector3d(1e6, 1e6, 1e6), Eigen::Vector3d(1e-9, 1e-9, 1e-9)}) {
        EXPECT_FALSE(ps.estimate(rgb, x)) << rgb.transpose();
        EXPECT_EQ(x, FitVector::Constant(7)) << "untouched on a miss";
    }
}

TEST(PosteriorStart, BadOptionsAreClearErrors) {
    auto expect_error = [](PosteriorOptions o, const char* what) {
        try {
            PosteriorStart ps(forward_map(), FitPrior{}, o);
            FAIL() << "accepted " << what;
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    };
    PosteriorOptions o;
    o.samples = 10;
    expect_error(o, "samples");
    o = {};
    o.occlusion_min = 1;
    expect_error(o, "occlusion_min");
    o = {};
    o.unoccluded_fraction = 1;
    expect_error(o, "unoccluded_fraction");
    o = {};
    o.chroma_cells = 12;  // no room for the padding around the draws
    expect_error(o, "lattice");
    o = {};
    o.brightness_cells = 3;
    expect_error(o, "lattice");
    o = {};
    o.blur_cells = -1;
    expect_error(o, "blur_cells");
}

}  // namespace
}  // namespace skinspace
