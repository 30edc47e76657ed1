// ForwardMap batch path (forward_batch.cpp) against the double reference path, color() and
// spectrum(): random tones inside the box, beyond it on every side, and non-finite values.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "forward/forward_map.h"
#include "forward/maps_fixture.h"

namespace skinspace {
namespace {

using testing::maps_table;

// Float interpolation and a float exp: ~1e-6 relative in practice (issue 4 allows 1e-5).
constexpr double kBatchRelTol = 1e-5;

// Random tones: 2/3 inside the table's box, the rest with one or more parameters pushed out
// (below the minimum, above the maximum, NaN or +-Inf).
std::vector<SkinParams> random_tones(const SkinTable& t, size_t n, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(0, 1);
    std::vector<SkinParams> ps(n);
    for (size_t i = 0; i < n; ++i) {
        std::array<double, kParamCount> a;
        for (int d = 0; d < kParamCount; ++d) {
            const Axis& ax = t.grid.axes[d];
            a[d] = ax.min + (ax.max - ax.min) * U(rng);
            if (i % 3 == 2 && U(rng) < 0.4) {
                const double span = ax.max - ax.min;
                switch (int(U(rng) * 5)) {
                    case 0: a[d] = ax.min - span * U(rng); break;
                    case 1: a[d] = ax.max + span * U(rng); break;
                    case 2: a[d] = std::nan(""); break;
                    case 3: a[d] = INFINITY; break;
                    default: a[d] = -INFINITY; break;
                }
            }
        }
        ps[i] = array_to_params(a);
    }
    return ps;
}

void expect_close(const Eigen::Vector3d& got, const Eigen::Vector3d& ref, double scale,
                  const char* what, size_t i) {
    for (int k = 0; k < 3; ++k)
        EXPECT_NEAR(got[k], ref[k], kBatchRelTol * scale) << what << " item " << i << " k " << k;
}

TEST(ForwardBatch, ColoursMatchReferencePath) {
    auto t = maps_table();
    for (auto interp : {ColorInterpolation::log_xyz, ColorInterpolation::xyz}) {
        ForwardMap f(t, interp);
        auto ps = random_tones(*t, 3000, 11);
        std::vector<ForwardColor> cs(ps.size());
        f.colors(ps.data(), ps.size(), cs.data());
        size_t n_clamped = 0;
        for (size_t i = 0; i < ps.size(); ++i) {
            ForwardColor ref = f.color(ps[i]);
            EXPECT_EQ(cs[i].clamped, ref.clamped) << "item " << i;
            n_clamped += ref.clamped;
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(cs[i].xyz[k], ref.xyz[k], kBatchRelTol * std::abs(ref.xyz[k]))
                    << "xyz item " << i << " k " << k;
            // rgb and Lab components can cross 0: relative to the vector's size.
            expect_close(cs[i].rgb_linear, ref.rgb_linear, ref.rgb_linear.norm(), "rgb", i);
            expect_close(cs[i].lab, ref.lab, ref.lab.norm(), "lab", i);
        }
        EXPECT_GT(n_clamped, ps.size() / 10);  // the out-of-box cases really are exercised
    }
}

TEST(ForwardBatch, SpectraMatchReferencePath) {
    auto t = maps_table();
    ForwardMap f(t);
    auto ps = random_tones(*t, 1000, 12);
    const size_t W = t->wavelengths();
    std::vector<float> sp(ps.size() * W);
    std::unique_ptr<bool[]> clamped(new bool[ps.size()]);
    f.spectra(ps.data(), ps.size(), sp.data(), clamped.get());
    std::vector<double> ref(W);
    for (size_t i = 0; i < ps.size(); ++i) {
        EXPECT_EQ(clamped[i], f.spectrum(ps[i], ref.data())) << "item " << i;
        for (size_t l = 0; l < W; ++l)
            EXPECT_NEAR(sp[i * W + l], ref[l], kBatchRelTol * ref[l]) << "item " << i << " l " << l;
    }
}

TEST(ForwardBatch, EmptyBatchIsANoOp) {
    ForwardMap f(maps_table());
    f.colors(nullptr, 0, nullptr);
    f.spectra(nullptr, 0, nullptr);
}

}  // namespace
}  // namespace skinspace
