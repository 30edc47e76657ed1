// ForwardMap: exact at the nodes, consistent Jacobian, clamping, other illuminants. The batch
// path is tested in forward_batch_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "forward/forward_map.h"
#include "forward/maps_fixture.h"

namespace skinspace {
namespace {

using testing::maps_table;

SkinParams node_params(const SkinTable& t, size_t node) {
    std::array<double, kParamCount> a;
    size_t rest = node;
    for (int d = kParamCount - 1; d >= 0; --d) {
        size_t n = size_t(t.grid.axes[d].nodes);
        a[d] = t.grid.axes[d].values()[rest % n];
        rest /= n;
    }
    return array_to_params(a);
}

// Node colours are stored as float; ln / exp in float round-trip to ~1e-7 relative.
constexpr double kNodeRelTol = 2e-6;

TEST(ForwardMap, ReproducesNodeColoursAndSpectra) {
    auto t = maps_table();
    for (auto interp : {ColorInterpolation::log_xyz, ColorInterpolation::xyz}) {
        ForwardMap f(t, interp);
        std::vector<float> ref(t->wavelengths());
        for (size_t node = 0; node < t->nodes(); node += 7) {
            SkinParams p = node_params(*t, node);
            ForwardColor c = f.color(p);
            EXPECT_FALSE(c.clamped) << "node " << node;
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(c.xyz[k], t->xyz[3 * node + k], kNodeRelTol * t->xyz[3 * node + k] + 1e-9)
                    << "node " << node << " k " << k;
            std::vector<double> s = f.spectrum(p);
            t->spectrum(node, ref.data());
            for (size_t l = 0; l < s.size(); ++l)
                EXPECT_NEAR(s[l], ref[l], 1e-5 * ref[l] + 1e-9) << "node " << node << " l " << l;
        }
    }
}

TEST(ForwardMap, JacobianMatchesFiniteDifferences) {
    auto t = maps_table();
    ForwardMap f(t);
    std::mt19937_64 rng(42);
    for (int trial = 0; trial < 50; ++trial) {
        WarpedParams u;
        for (int d = 0; d < kParamCount; ++d) {
            std::uniform_real_distribution<double> U(f.u_min(d), f.u_max(d));
            u[d] = U(rng);
        }
        Eigen::Matrix<double, 3, kParamCount> J;
        Eigen::Vector3d x0 = f.xyz_warped(u, &J);
        for (int d = 0; d < kParamCount; ++d) {
            // Central difference with a step far below a cell (the map is multilinear inside it,
            // so the only error is rounding and the exp's curvature, ~h^2).
            double h = 1e-6 * (f.u_max(d) - f.u_min(d));
            WarpedParams up = u, dn = u;
            up[d] += h;
            dn[d] -= h;
            Eigen::Vector3d fd = (f.xyz_warped(up) - f.xyz_warped(dn)) / (2 * h);
            for (int k = 0; k < 3; ++k)
                EXPECT_NEAR(J(k, d), fd[k], 1e-4 * (std::abs(fd[k]) + x0[k]))
                    << "trial " << trial << " axis " << d << " k " << k;
        }
    }
}

TEST(ForwardMap, ClampsOutOfRangeAndFlagsIt) {
    auto t = maps_table();
    ForwardMap f(t);
    SkinParams in;
    EXPECT_FALSE(f.color(in).clamped);
    SkinParams out = in;
    out.melanin = 5.0;
    out.thickness_um = -3;
    ForwardColor c = f.color(out);
    EXPECT_TRUE(c.clamped);
    SkinParams clamped = in;
    clamped.melanin = t->grid.axes[0].max;
    clamped.thickness_um = t->grid.axes[4].min;
    ForwardColor ref = f.color(clamped);
    EXPECT_NEAR((c.xyz - ref.xyz).norm(), 0, 1e-12);
    SkinParams bad = in;
    bad.blood = std::nan("");
    bad.oxygenation = INFINITY;
    ForwardColor b = f.color(bad);
    EXPECT_TRUE(b.clamped);
    EXPECT_TRUE(b.xyz.allFinite() && b.lab.allFinite() && b.rgb_linear.allFinite());
    std::vector<double> s(t->wavelengths());
    EXPECT_TRUE(f.spectrum(bad, s.data()));
    for (double v : s) EXPECT_TRUE(std::isfinite(v));
}

TEST(ForwardMap, SpectrumColourAgreesWithInterpolatedColour) {
    auto t = maps_table();
    ForwardMap f(t);
    ColorMatcher d65(t->wavelengths_nm, "D65", "2");
    ColorMatcher a(t->wavelengths_nm, "A", "2");
    SkinParams p;  // the default tone, off-grid
    ForwardColor c = f.color(p);
    Eigen::Vector3d from_spectrum = f.xyz_with(p, d65);
    // Differ only by the PCA truncation (8 components here) and by interpolating ln R rather than
    // ln XYZ: both well below a just-noticeable difference.
    double de = ciede2000(c.lab, xyz_to_lab(from_spectrum, d65.white_xyz()));
    EXPECT_LT(de, 0.5) << "xyz " << c.xyz.transpose() << " vs " << from_spectrum.transpose();
    Eigen::Vector3d under_a = f.xyz_with(p, a);
    EXPECT_GT((under_a - from_spectrum).norm(), 1e-3);  // a different illuminant really is used
}

}  // namespace
}  // namespace skinspace
