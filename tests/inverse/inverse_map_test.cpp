// InverseMap on the small test table: exact kNN, closure, bounds, bad inputs, batch = single.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "forward/maps_fixture.h"
#include "inverse/inverse_map.h"

namespace skinspace {
namespace {

std::shared_ptr<const ForwardMap> forward_map() {
    static auto f = std::make_shared<const ForwardMap>(testing::maps_table());
    return f;
}

TEST(KnnIndex, EqualsBruteForce) {
    std::mt19937_64 rng(3);
    std::normal_distribution<float> N(0, 1);
    for (size_t n : {1, 5, 300, 5000}) {
        std::vector<float> pts(3 * n);
        for (float& v : pts) v = N(rng);
        KnnIndex index(pts);
        for (int q = 0; q < 200; ++q) {
            float query[3] = {2 * N(rng), 2 * N(rng), 2 * N(rng)};
            size_t k = 1 + size_t(q % 12);
            std::vector<size_t> i1(k), i2(k);
            std::vector<float> d1(k), d2(k);
            size_t m1 = index.knn(query, k, i1.data(), d1.data());
            size_t m2 = knn_brute_force(pts, query, k, i2.data(), d2.data());
            ASSERT_EQ(m1, m2);
            for (size_t j = 0; j < m1; ++j) {
                // Same distances (ties could swap indices; random floats have none in practice).
                EXPECT_FLOAT_EQ(d1[j], d2[j]) << "n " << n << " query " << q << " rank " << j;
                EXPECT_EQ(i1[j], i2[j]) << "n " << n << " query " << q << " rank " << j;
            }
        }
    }
}

TEST(InverseMap, ClosureOnHeldOutTonesStaysInRange) {
    InverseMap inv(forward_map());
    const ForwardMap& f = inv.forward();
    std::mt19937_64 rng(17);
    std::vector<double> de;
    for (int i = 0; i < 200; ++i) {
        SkinParams p = testing::random_typical(rng);
        ForwardColor c = f.color(p);
        InverseResult r = inv.invert(c.rgb_linear);
        ForwardColor back = f.color(r.params);
        EXPECT_FALSE(back.clamped) << "the fit left the table's ranges, tone " << i;
        EXPECT_GT(r.occlusion, 0);
        EXPECT_LE(r.occlusion, 1);
        double d = ciede2000(xyz_to_lab(r.occlusion * back.xyz, f.white_xyz()), c.lab);
        EXPECT_NEAR(d, r.residual_de00, 1e-9);
        EXPECT_TRUE(r.in_gamut) << "tone " << i << " residual " << r.residual_de00;
        de.push_back(d);
    }
    std::sort(de.begin(), de.end());
    // Issue 4 targets (median <= 0.05, p99 <= 0.3) hold on this coarse table too: the fit
    // matches the forward map's own colours, so the grid resolution does not enter.
    EXPECT_LE(de[de.size() / 2], 0.05);
    EXPECT_LE(de[size_t(0.99 * (de.size() - 1))], 0.3);
}

TEST(InverseMap, AnyInputGivesFiniteOutput) {
    InverseMap inv(forward_map());
    double inf = INFINITY, nan = NAN;
    std::vector<Eigen::Vector3d> bad = {{0, 0, 1},   {0, 0, 0},     {1, 1, 1},       {-0.1, 0.2, 0.3},
                                        {nan, 0.2, 0.2}, {inf, 0.2, 0.2}, {-inf, nan, 1}, {1e6, 1e6, 1e6}};
    for (const auto& c : bad) {
        InverseResult r = inv.invert(c);
        auto p = params_to_array(r.params);
        for (double v : p) EXPECT_TRUE(std::isfinite(v)) << c.transpose();
        EXPECT_TRUE(std::isfinite(r.occlusion) && std::isfinite(r.residual_de00)) << c.transpose();
        for (double v : r.uncertainty) EXPECT_TRUE(std::isfinite(v)) << c.transpose();
        EXPECT_FALSE(r.in_gamut) << c.transpose();
    }
}

TEST(InverseMap, BatchEqualsSingle) {
    InverseMap inv(forward_map());
    std::mt19937_64 rng(5);
    std::vector<float> rgb;
    for (int i = 0; i < 64; ++i) {
        Eigen::Vector3d c = inv.forward().color(testing::random_typical(rng)).rgb_linear;
        for (int k = 0; k < 3; ++k) rgb.push_back(float(c[k]));
    }
    std::vector<InverseResult> out(64);
    inv.invert_batch(rgb.data(), 64, out.data());
    for (int i = 0; i < 64; ++i) {
        InverseResult r = inv.invert(Eigen::Vector3d(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]));
        EXPECT_EQ(r.params.melanin, out[i].params.melanin) << i;
        EXPECT_EQ(r.occlusion, out[i].occlusion) << i;
    }
}

// Occluded typical tones: the fit still matches the colour, stays in the table's ranges, and
// keeps o in (0, 1]; the staged and the unstaged fit both do.
TEST(InverseMap, OccludedTonesAreMatchedInRange) {
    for (bool staged : {true, false}) {
        InverseOptions opt;
        opt.prior.staged = staged;
        InverseMap inv(forward_map(), opt);
        const ForwardMap& f = inv.forward();
        std::mt19937_64 rng(23);
        std::uniform_real_distribution<double> O(0.3, 1.0);
        std::vector<double> de;
        for (int i = 0; i < 100; ++i) {
            double o = O(rng);
            ForwardColor c = f.color(testing::random_typical(rng));
            InverseResult r = inv.invert(o * c.rgb_linear);
            EXPECT_FALSE(f.color(r.params).clamped) << "staged " << staged << " tone " << i;
            EXPECT_GT(r.occlusion, 0);
            EXPECT_LE(r.occlusion, 1);
            de.push_back(r.residual_de00);
        }
        std::sort(de.begin(), de.end());
        EXPECT_LE(de[de.size() / 2], 0.05) << "staged " << staged;
        EXPECT_LE(de[size_t(0.99 * (de.size() - 1))], 0.3) << "staged " << staged;
    }
}

// Every kNN space gives a start from which the fit closes (fallback_de00 0: the table-node
// fit runs for every colour, and the lower cost of the two is kept).
TEST(InverseMap, EveryKnnSpaceCloses) {
    for (const char* space : {"linear_rgb", "log_rgb", "lab", "chroma"}) {
        InverseOptions opt;
        opt.knn_space = parse_knn_space(space);
        opt.fallback_de00 = 0;
        EXPECT_STREQ(knn_space_name(opt.knn_space), space);
        InverseMap inv(forward_map(), opt);
        std::mt19937_64 rng(31);
        for (int i = 0; i < 20; ++i) {
            InverseResult r = inv.invert(inv.forward().color(testing::random_typical(rng)).rgb_linear);
            EXPECT_LT(r.residual_de00, 0.3) << space << " tone " << i;
        }
    }
}

// The prior's typical-skin wall: a fit started far outside typical skin (blood and melanin at
// the top of the table) comes back to a typical solution when the colour has one.
TEST(InverseMap, FitReturnsFromOutsideTypicalSkin) {
    InverseMap inv(forward_map());
    const ForwardMap& f = inv.forward();
    SkinParams p;  // defaults are typical skin
    Eigen::Vector3d rgb = f.color(p).rgb_linear;
    FitVector x0;
    for (int d = 0; d < kParamCount; ++d) x0[d] = f.u_max(d);
    x0[kParamCount] = 0;
    InverseResult r = inv.invert_from(rgb, x0);
    EXPECT_LT(r.residual_de00, 0.3);
    EXPECT_LE(r.params.blood, inv.options().prior.typical_max[2] * 1.05);
    EXPECT_LE(r.params.melanin, inv.options().prior.typical_max[0] * 1.05);
    // A non-finite start coordinate is replaced by the prior centre.
    x0[0] = NAN;
    r = inv.invert_from(rgb, x0);
    EXPECT_TRUE(std::isfinite(r.params.melanin));
}

// A texture's repeated colours: the batch inverts each distinct colour once and copies; the
// result equals the per-colour inversion for every pixel.
TEST(InverseMap, BatchWithRepeatedColoursEqualsSingle) {
    InverseMap inv(forward_map());
    std::mt19937_64 rng(8);
    std::vector<Eigen::Vector3d> palette;
    for (int i = 0; i < 10; ++i) palette.push_back(0.7 * inv.forward().color(testing::random_typical(rng)).rgb_linear);
    palette.push_back({NAN, 0.1, 0.1});
    std::vector<float> rgb;
    std::uniform_int_distribution<size_t> pick(0, palette.size() - 1);
    const size_t n = 500;
    for (size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d& c = palette[pick(rng)];
        for (int k = 0; k < 3; ++k) rgb.push_back(float(c[k]));
    }
    std::vector<InverseResult> out(n);
    inv.invert_batch(rgb.data(), n, out.data());
    for (size_t i = 0; i < n; ++i) {
        InverseResult r = inv.invert(Eigen::Vector3d(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]));
        EXPECT_EQ(r.params.melanin, out[i].params.melanin) << i;
        EXPECT_EQ(r.params.blood, out[i].params.blood) << i;
        EXPECT_EQ(r.occlusion, out[i].occlusion) << i;
        EXPECT_EQ(r.in_gamut, out[i].in_gamut) << i;
    }
}

TEST(InverseMap, RejectsBadOptions) {
    InverseOptions o;
    o.k = 0;
    EXPECT_THROW(InverseMap(forward_map(), o), std::invalid_argument);
    o = InverseOptions{};
    o.occlusion_levels = {1.5};
    EXPECT_THROW(InverseMap(forward_map(), o), std::invalid_argument);
    EXPECT_THROW(parse_knn_space("hsv"), std::invalid_argument);
    o = InverseOptions{};
    o.occlusion_levels = {};
    EXPECT_THROW(InverseMap(forward_map(), o), std::invalid_argument);
}

}  // namespace
}  // namespace skinspace
