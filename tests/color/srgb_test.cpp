// Tests for src/color/srgb.h: the matrix against IEC 61966-2-1, neutrality of the realised
// white, round trips, and the transfer curve.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cstdio>
#include <random>

#include "color/srgb.h"

namespace skinspace {
namespace {

TEST(Srgb, RealisedWhiteMapsToOneOneOne) {
    constexpr double kTol = 1e-12;
    const Eigen::Vector3d rgb = xyz_to_linear_srgb(srgb_white_xyz());
    std::printf("[ figure   ] linear sRGB of the D65/2deg perfect reflector = (%.9f, %.9f, %.9f)\n",
                rgb.x(), rgb.y(), rgb.z());
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(rgb[i], 1.0, kTol) << i;
}

TEST(Srgb, MatrixIsCloseToIec61966Published) {
    // IEC 61966-2-1:1999 (amendment 1) XYZ -> linear sRGB, 4 decimals as published.
    Eigen::Matrix3d iec;
    iec << 3.2406, -1.5372, -0.4986,
          -0.9689, 1.8758, 0.0415,
           0.0557, -0.2040, 1.0570;
    // The realised white differs by ~3e-4 from (0.3127, 0.3290), and the published -0.9689 is
    // itself 3.4e-4 from what the IEC primaries and white give (-0.969244); see srgb.h.
    constexpr double kTol = 4e-4;
    const Eigen::Matrix3d m = xyz_to_linear_srgb_matrix();
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(m(r, c), iec(r, c), kTol) << r << "," << c;
    // Luminance row of the inverse: Y = 0.2126 R + 0.7152 G + 0.0722 B (Rec.709).
    const Eigen::Matrix3d fwd = linear_srgb_to_xyz_matrix();
    EXPECT_NEAR(fwd(1, 0), 0.2126, 1e-4);
    EXPECT_NEAR(fwd(1, 1), 0.7152, 1e-4);
    EXPECT_NEAR(fwd(1, 2), 0.0722, 1e-4);
}

TEST(Srgb, XyzRoundTrip) {
    constexpr double kTol = 1e-14;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-0.2, 1.2);
    Eigen::MatrixX3d xyz(50, 3);
    for (Eigen::Index i = 0; i < xyz.size(); ++i) xyz.data()[i] = u(rng);
    const Eigen::MatrixX3d back = linear_srgb_to_xyz_rows(xyz_to_linear_srgb_rows(xyz));
    EXPECT_NEAR((back - xyz).cwiseAbs().maxCoeff(), 0.0, kTol);
    for (Eigen::Index i = 0; i < xyz.rows(); ++i) {
        const Eigen::Vector3d x = xyz.row(i).transpose();
        EXPECT_NEAR((linear_srgb_to_xyz(xyz_to_linear_srgb(x)) - x).cwiseAbs().maxCoeff(), 0.0, kTol);
    }
}

TEST(Srgb, RgbToXyzMatrixFromPrimariesReproducesWhite) {
    constexpr double kTol = 1e-14;
    const Eigen::Vector3d white(0.9504559270516716, 1.0, 1.0890577507598784);  // (0.3127, 0.3290)
    const Eigen::Matrix3d m = rgb_to_xyz_matrix({0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}, white);
    EXPECT_NEAR((m * Eigen::Vector3d::Ones() - white).cwiseAbs().maxCoeff(), 0.0, kTol);
    EXPECT_NEAR(m(0, 0), 0.412390799266, 1e-11);  // the primaries' published NPM entry
}

TEST(Srgb, TransferCurveReferenceValuesAndRoundTrip) {
    constexpr double kTol = 1e-6;
    EXPECT_NEAR(srgb_decode(0.5), 0.214041, kTol);
    EXPECT_NEAR(srgb_encode(0.214041140), 0.5, kTol);
    EXPECT_EQ(srgb_decode(0.0), 0.0);
    EXPECT_NEAR(srgb_decode(1.0), 1.0, 1e-15);
    for (double v = -0.5; v <= 1.5; v += 0.01)
        EXPECT_NEAR(srgb_encode(srgb_decode(v)), v, 1e-12) << v;
}

}  // namespace
}  // namespace skinspace
