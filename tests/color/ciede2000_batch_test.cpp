// Tests for src/color/ciede2000_batch.h: the float batch CIEDE2000 against the published pairs
// of Sharma, Wu & Dalal 2005 (Table 1, as in ciede2000_test.cpp), against the double
// ciede2000(xyz_to_lab(...)) on random pairs (the oracle), and at the edges of its domain.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <vector>

#include "color/ciede2000.h"
#include "color/ciede2000_batch.h"
#include "color/cielab.h"

namespace skinspace {
namespace {

// D65 / 2 degree white as ColorMatcher computes it (also cielab_test.cpp), rounded to float
// once: the double oracle gets the very same white.
const float kWhiteF[3] = {0.9504296694021496f, 1.0f, 1.0888005470297513f};
const Eigen::Vector3d kWhite(kWhiteF[0], kWhiteF[1], kWhiteF[2]);

constexpr double kPi = 3.14159265358979323846;

// Error budget of the float path against double on the same float XYZ, from the unit roundoff
// u = 2^-24 = 6.0e-8 (first order). f(t) = cbrt(t) costs < 2u relative (core/fast_math.h: 1e-7)
// and is at most ~1.3 over the test's colours, so |df| < 1.6e-7; a* = 500 (fx - fy) and
// b* = 200 (fy - fz) amplify that to |da*| < 1.6e-4, |db*| < 6.2e-5, |dL*| < 116 |df| = 1.8e-5.
// The difference of two colours moves by at most twice that (Euclidean 3.4e-4), and dE00 is
// Lipschitz in it with constant < (1 + G) sqrt(1 + |R_T| / 2) < 1.5 * 1.37 = 2.1, so 7.1e-4;
// the float arithmetic of the formula itself on Lab of magnitude <= ~120 adds < 1e-4 (measured
// 6e-5 with a correctly rounded cube root). Hence:
constexpr double kAbsTol = 8e-4;   // for dE00 <= 10
constexpr double kRelTol = 1e-4;   // above: 8e-4 / 10, rounded up
constexpr double kSmallDe = 10.0;

// Hue angle h' and chroma C' of both colours in double, as ciede2000.cpp computes them: the
// oracle's side of the 180-degree discontinuity.
struct HuePair {
    double dh_raw_deg, c1p, c2p;
};

HuePair hue_pair(const Eigen::Vector3d& lab1, const Eigen::Vector3d& lab2) {
    const double c_bar = 0.5 * (std::hypot(lab1.y(), lab1.z()) + std::hypot(lab2.y(), lab2.z()));
    const double c7 = std::pow(c_bar, 7.0);
    const double g = 0.5 * (1.0 - std::sqrt(c7 / (c7 + 6103515625.0)));
    auto hue = [&](const Eigen::Vector3d& lab) {
        const double h = std::atan2(lab.z(), (1.0 + g) * lab.y()) * 180.0 / kPi;
        return h < 0.0 ? h + 360.0 : h;
    };
    return {hue(lab2) - hue(lab1), std::hypot((1.0 + g) * lab1.y(), lab1.z()),
            std::hypot((1.0 + g) * lab2.y(), lab2.z())};
}

// True when the pair's hue difference is within float reach of 180 degrees, where CIEDE2000 is
// discontinuous (ciede2000_batch.h): the float hue of a colour is off by up to |da*, db*| / C'
// radians (|da*| < 1.6e-4 above; 2e-4 with margin), plus the float path's tie margin 5e-4.
bool near_hue_discontinuity(const HuePair& p) {
    const double c_min = std::min(p.c1p, p.c2p);
    if (c_min <= 0.0) return false;  // achromatic: no hue branch
    const double band_deg = 5e-4 + 2.0 * (180.0 / kPi) * 2e-4 / c_min;
    return std::abs(std::abs(p.dh_raw_deg) - 180.0) < band_deg;
}

struct PairSet {
    std::vector<float> x1, y1, z1, x2, y2, z2;
    void add(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
        x1.push_back(float(a.x())), y1.push_back(float(a.y())), z1.push_back(float(a.z()));
        x2.push_back(float(b.x())), y2.push_back(float(b.y())), z2.push_back(float(b.z()));
    }
    void add_lab(const Eigen::Vector3d& lab1, const Eigen::Vector3d& lab2) {
        add(lab_to_xyz(lab1, kWhite), lab_to_xyz(lab2, kWhite));
    }
    std::size_t size() const { return x1.size(); }
    std::vector<float> run() const {
        std::vector<float> out(size());
        ciede2000_xyz_batch(x1.data(), y1.data(), z1.data(), x2.data(), y2.data(), z2.data(), size(),
                            kWhiteF, out.data());
        return out;
    }
    Eigen::Vector3d lab1(std::size_t i) const { return xyz_to_lab(Eigen::Vector3d(x1[i], y1[i], z1[i]), kWhite); }
    Eigen::Vector3d lab2(std::size_t i) const { return xyz_to_lab(Eigen::Vector3d(x2[i], y2[i], z2[i]), kWhite); }
};

// The 34 pairs of Sharma, Wu & Dalal 2005 Table 1 (doi:10.1002/col.20070), L1 a1 b1 L2 a2 b2 dE00;
// the same transcription as ciede2000_test.cpp.
const double kSharma[34][7] = {
    {50.0000, 2.6772, -79.7751, 50.0000, 0.0000, -82.7485, 2.0425},
    {50.0000, 3.1571, -77.2803, 50.0000, 0.0000, -82.7485, 2.8615},
    {50.0000, 2.8361, -74.0200, 50.0000, 0.0000, -82.7485, 3.4412},
    {50.0000, -1.3802, -84.2814, 50.0000, 0.0000, -82.7485, 1.0000},
    {50.0000, -1.1848, -84.8006, 50.0000, 0.0000, -82.7485, 1.0000},
    {50.0000, -0.9009, -85.5211, 50.0000, 0.0000, -82.7485, 1.0000},
    {50.0000, 0.0000, 0.0000, 50.0000, -1.0000, 2.0000, 2.3669},
    {50.0000, -1.0000, 2.0000, 50.0000, 0.0000, 0.0000, 2.3669},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0009, 7.1792},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0010, 7.1792},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0011, 7.2195},
    {50.0000, 2.4900, -0.0010, 50.0000, -2.4900, 0.0012, 7.2195},
    {50.0000, -0.0010, 2.4900, 50.0000, 0.0009, -2.4900, 4.8045},
    {50.0000, -0.0010, 2.4900, 50.0000, 0.0010, -2.4900, 4.8045},
    {50.0000, -0.0010, 2.4900, 50.0000, 0.0011, -2.4900, 4.7461},
    {50.0000, 2.5000, 0.0000, 50.0000, 0.0000, -2.5000, 4.3065},
    {50.0000, 2.5000, 0.0000, 73.0000, 25.0000, -18.0000, 27.1492},
    {50.0000, 2.5000, 0.0000, 61.0000, -5.0000, 29.0000, 22.8977},
    {50.0000, 2.5000, 0.0000, 56.0000, -27.0000, -3.0000, 31.9030},
    {50.0000, 2.5000, 0.0000, 58.0000, 24.0000, 15.0000, 19.4535},
    {50.0000, 2.5000, 0.0000, 50.0000, 3.1736, 0.5854, 1.0000},
    {50.0000, 2.5000, 0.0000, 50.0000, 3.2972, 0.0000, 1.0000},
    {50.0000, 2.5000, 0.0000, 50.0000, 1.8634, 0.5757, 1.0000},
    {50.0000, 2.5000, 0.0000, 50.0000, 3.2592, 0.3350, 1.0000},
    {60.2574, -34.0099, 36.2677, 60.4626, -34.1751, 39.4387, 1.2644},
    {63.0109, -31.0961, -5.8663, 62.8187, -29.7946, -4.0864, 1.2630},
    {61.2901, 3.7196, -5.3901, 61.4292, 2.2480, -4.9620, 1.8731},
    {35.0831, -44.1164, 3.7933, 35.0232, -40.0716, 1.5901, 1.8645},
    {22.7233, 20.0904, -46.6940, 23.0331, 14.9730, -42.5619, 2.0373},
    {36.4612, 47.8580, 18.3852, 36.2715, 50.5065, 21.2231, 1.4146},
    {90.8027, -2.0831, 1.4410, 91.1528, -1.6435, 0.0447, 1.4441},
    {90.9257, -0.5406, -0.9208, 88.6381, -0.8985, -0.7239, 1.5381},
    {6.7747, -0.2908, -2.4247, 5.8714, -0.0985, -2.2286, 0.6377},
    {2.0776, 0.0795, -1.1350, 0.9033, -0.0636, -0.5514, 0.9082},
};

TEST(Ciede2000Batch, SharmaWuDalalTable1LabVariant) {
    // The table's 4 decimals (rounding 5e-5) plus the float path's own error on Lab input
    // (< 1e-4, the last term of the budget above).
    constexpr double kTol = 1.5e-4;
    std::vector<float> c[6];
    for (const auto& p : kSharma)
        for (int k = 0; k < 6; ++k) c[k].push_back(float(p[k]));
    std::vector<float> out(34), swapped(34);
    ciede2000_lab_batch(c[0].data(), c[1].data(), c[2].data(), c[3].data(), c[4].data(),
                        c[5].data(), 34, out.data());
    ciede2000_lab_batch(c[3].data(), c[4].data(), c[5].data(), c[0].data(), c[1].data(),
                        c[2].data(), 34, swapped.data());
    double worst = 0.0;
    for (int i = 0; i < 34; ++i) {
        worst = std::max(worst, std::abs(out[i] - kSharma[i][6]));
        EXPECT_NEAR(out[i], kSharma[i][6], kTol) << "pair " << i + 1;
        EXPECT_NEAR(swapped[i], out[i], kTol) << "pair " << i + 1 << " not symmetric";
    }
    std::printf("[ figure   ] float batch CIEDE2000 vs Sharma et al. Table 1: max |error| = %.2e over 34 pairs\n",
                worst);
}

// Over 100k pairs against the double path on the same float XYZ: general colours (L* 0-100,
// a*, b* -60..60), skin-like colours with small differences (the fit residual's regime),
// near-neutral colours, pairs with hues about 180 degrees apart, and identical pairs.
TEST(Ciede2000Batch, MatchesDoublePathOnRandomPairs) {
    constexpr int kPerKind = 25000;
    std::mt19937_64 rng(20261214);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    auto u = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
    std::normal_distribution<double> nd(0.0, 1.0);
    PairSet s;
    for (int i = 0; i < kPerKind; ++i)  // general
        s.add_lab({u(0, 100), u(-60, 60), u(-60, 60)}, {u(0, 100), u(-60, 60), u(-60, 60)});
    for (int i = 0; i < kPerKind; ++i) {  // skin-like, small differences
        const Eigen::Vector3d lab(u(20, 85), u(0, 35), u(0, 40));
        s.add_lab(lab, lab + 2.0 * Eigen::Vector3d(nd(rng), nd(rng), nd(rng)));
    }
    for (int i = 0; i < kPerKind; ++i) {  // near-neutral, chroma < ~1.4
        const double l = u(0, 100);
        s.add_lab({l, u(-1, 1), u(-1, 1)}, {l + u(-2, 2), u(-1, 1), u(-1, 1)});
    }
    for (int i = 0; i < kPerKind; ++i) {  // hue differences 180 +- 2 degrees
        const double h = u(0, 2 * kPi), dh = kPi + u(-2, 2) * kPi / 180.0;
        const double c1 = u(0.5, 60), c2 = u(0.5, 60), l = u(10, 90);
        s.add_lab({l, c1 * std::cos(h), c1 * std::sin(h)},
                  {l + u(-5, 5), c2 * std::cos(h + dh), c2 * std::sin(h + dh)});
    }
    const std::size_t n_random = s.size();
    for (int i = 0; i < 1001; ++i) {  // identical pairs (odd count: the loop's scalar tail too)
        const Eigen::Vector3d lab(u(0, 100), u(-60, 60), u(-60, 60));
        s.add_lab(lab, lab);
    }
    const std::vector<float> out = s.run();

    double worst_abs = 0.0, worst_rel = 0.0, sum_sq = 0.0;
    std::size_t skipped = 0, failures = 0;
    for (std::size_t i = 0; i < s.size(); ++i) {
        const Eigen::Vector3d lab1 = s.lab1(i), lab2 = s.lab2(i);
        if (i >= n_random) {
            EXPECT_EQ(out[i], 0.0f) << "identical pair " << lab1.transpose();
            continue;
        }
        if (near_hue_discontinuity(hue_pair(lab1, lab2))) {
            ++skipped;
            EXPECT_TRUE(std::isfinite(out[i]) && out[i] >= 0.0f);
            continue;
        }
        const double ref = ciede2000(lab1, lab2);
        const double err = std::abs(out[i] - ref);
        sum_sq += err * err;
        const bool small = ref <= kSmallDe;
        if (small) worst_abs = std::max(worst_abs, err);
        else worst_rel = std::max(worst_rel, err / ref);
        if (err > (small ? kAbsTol : kRelTol * ref) && ++failures <= 10)
            ADD_FAILURE() << "pair " << i << ": Lab " << lab1.transpose() << " vs " << lab2.transpose()
                          << ": float " << out[i] << ", double " << ref;
    }
    EXPECT_EQ(failures, 0u);
    // The excluded band is a small fraction (near-neutral and 180-degree pairs only).
    EXPECT_LT(skipped, n_random / 100) << skipped << " pairs near the hue discontinuity";
    std::printf("[ figure   ] float batch vs double CIEDE2000, %zu random pairs: max |error| = %.2e "
                "(dE00 <= 10), max relative = %.2e (above), RMS = %.2e; %zu near the 180-degree "
                "hue discontinuity not compared\n",
                n_random, worst_abs, worst_rel, std::sqrt(sum_sq / double(n_random - skipped)), skipped);
}

TEST(Ciede2000Batch, EdgesZeroNegativeHugeNonFinite) {
    const float nan = std::nanf(""), inf = INFINITY;
    PairSet s;
    s.add({0, 0, 0}, {0, 0, 0});                                          // 0: black vs black
    s.add({0, 0, 0}, kWhite);                                            // 1: black vs white
    s.add({0.2, 0.3, 0.1}, {0.2, 0.3, 0.1});                              // 2: identical
    s.add({-0.01, 0.02, -0.005}, {0.001, 0.0, 0.002});                    // 3: negative XYZ
    s.add({1e30, 2e30, 1e30}, {0.5, 0.5, 0.5});                           // 4: huge, finite
    s.add({nan, 0.3, 0.1}, {0.2, 0.3, 0.1});                              // 5: NaN
    s.add({0.2, 0.3, 0.1}, {0.2, inf, 0.1});                              // 6: +Inf
    s.add({0.2, 0.3, -inf}, {0.2, 0.3, 0.1});                             // 7: -Inf
    s.add({0.4, 0.35, 0.3}, {0.41, 0.36, 0.28});                          // 8: a normal pair
    const std::vector<float> out = s.run();
    EXPECT_EQ(out[0], 0.0f);
    EXPECT_EQ(out[2], 0.0f);
    for (int i : {1, 3, 8})
        EXPECT_NEAR(out[i], ciede2000(s.lab1(i), s.lab2(i)), kAbsTol * std::max(1.0, out[i] / kSmallDe))
            << "pair " << i;
    EXPECT_TRUE(std::isfinite(out[4]) && out[4] > 100.0f) << out[4];
    for (int i : {5, 6, 7}) EXPECT_TRUE(std::isnan(out[i])) << "pair " << i << ": " << out[i];

    // In place (out = x1), and the Lab variant's NaN.
    std::vector<float> x1 = s.x1;
    ciede2000_xyz_batch(x1.data(), s.y1.data(), s.z1.data(), s.x2.data(), s.y2.data(), s.z2.data(),
                        s.size(), kWhiteF, x1.data());
    for (std::size_t i = 0; i < s.size(); ++i)
        if (std::isnan(out[i])) EXPECT_TRUE(std::isnan(x1[i]));
        else EXPECT_EQ(x1[i], out[i]) << "pair " << i;
    const float l1[2] = {50, nan}, a1[2] = {10, 0}, b1[2] = {10, 0}, l2[2] = {50, 50}, a2[2] = {10, 0};
    float lab_out[2];
    ciede2000_lab_batch(l1, a1, b1, l2, a2, b1, 2, lab_out);
    EXPECT_EQ(lab_out[0], 0.0f);
    EXPECT_TRUE(std::isnan(lab_out[1]));
    ciede2000_xyz_batch(nullptr, nullptr, nullptr, nullptr, nullptr, nullptr, 0, kWhiteF, nullptr);
}

TEST(Ciede2000Batch, RejectsBadWhite) {
    const float x = 0.5f;
    float out = 0.0f;
    for (const float bad : {0.0f, -1.0f, std::nanf(""), INFINITY}) {
        const float white[3] = {0.95f, bad, 1.09f};
        try {
            ciede2000_xyz_batch(&x, &x, &x, &x, &x, &x, 1, white, &out);
            ADD_FAILURE() << "white Y = " << bad << " accepted";
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("must be positive and finite"), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace skinspace
