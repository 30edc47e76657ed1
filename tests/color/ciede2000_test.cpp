// Tests for src/color/ciede2000.h against the 34 pairs of Table 1 of G. Sharma, W. Wu,
// E. N. Dalal, "The CIEDE2000 color-difference formula: implementation notes, supplementary test
// data, and mathematical observations", Color Res. Appl. 30:21-30 (2005), doi:10.1002/col.20070
// (data file: https://hajim.rochester.edu/ece/sites/gsharma/ciede2000/dataNprograms/ciede2000testdata.txt).
// Typed in from the paper's table; cross-checked against two independent public transcriptions.
// Pair 14 sits exactly on the |dh'| = 180 degree discontinuity (see ciede2000.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "color/ciede2000.h"

namespace skinspace {
namespace {

struct SharmaPair {
    double l1, a1, b1, l2, a2, b2, de00;
};

const SharmaPair kSharma[] = {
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

TEST(Ciede2000, SharmaWuDalalTable1) {
    // The table gives 4 decimals, so 1e-4 allows the rounding of the published value (5e-5)
    // plus margin.
    constexpr double kTol = 1e-4;
    ASSERT_EQ(std::size(kSharma), 34u);
    double worst = 0.0;
    int i = 0;
    for (const SharmaPair& p : kSharma) {
        ++i;
        const Eigen::Vector3d lab1(p.l1, p.a1, p.b1), lab2(p.l2, p.a2, p.b2);
        const double de = ciede2000(lab1, lab2);
        worst = std::max(worst, std::abs(de - p.de00));
        EXPECT_NEAR(de, p.de00, kTol) << "pair " << i << ": " << lab1.transpose() << " vs "
                                       << lab2.transpose();
        EXPECT_NEAR(ciede2000(lab2, lab1), de, 1e-12) << "pair " << i << " not symmetric";
    }
    std::printf("[ figure   ] CIEDE2000 vs Sharma et al. Table 1: max |error| = %.2e over 34 pairs\n",
                worst);
}

TEST(Ciede2000, ZeroForIdenticalAndWeightsScaleLightness) {
    const Eigen::Vector3d lab(40.0, 15.0, -20.0);
    EXPECT_EQ(ciede2000(lab, lab), 0.0);
    // A pure lightness difference around mean L = 50 (S_L = 1): dE = |dL| / kL.
    const Eigen::Vector3d a(49, 0, 0), b(51, 0, 0);
    EXPECT_NEAR(ciede2000(a, b), 2.0, 1e-12);
    Ciede2000Weights w;
    w.k_l = 2.0;
    EXPECT_NEAR(ciede2000(a, b, w), 1.0, 1e-12);
}

}  // namespace
}  // namespace skinspace
