// Tests for src/color/cielab.h: white, round trips on both branches of f, the Jacobian against
// central finite differences, and errors.
#include <gtest/gtest.h>

#include <random>
#include <stdexcept>

#include "color/cielab.h"

namespace skinspace {
namespace {

const Eigen::Vector3d kD65White(0.9504296694021496, 1.0, 1.0888005470297513);

TEST(Cielab, WhiteIsL100AndKnownGreys) {
    constexpr double kTol = 1e-12;
    const Eigen::Vector3d lab = xyz_to_lab(kD65White, kD65White);
    EXPECT_NEAR(lab.x(), 100.0, kTol);
    EXPECT_NEAR(lab.y(), 0.0, kTol);
    EXPECT_NEAR(lab.z(), 0.0, kTol);
    // Y = 0.18 -> L* = 116 * 0.18^(1/3) - 16 = 49.4961076
    EXPECT_NEAR(xyz_to_lab(0.18 * kD65White, kD65White).x(), 49.4961076, 1e-6);
    // Dark branch: Y = 0.001 -> L* = 903.2963 * 0.001
    EXPECT_NEAR(xyz_to_lab(0.001 * kD65White, kD65White).x(), 24389.0 / 27.0 * 0.001, 1e-9);
}

TEST(Cielab, XyzLabXyzRoundTrip) {
    constexpr double kTol = 1e-12;
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> u(-0.01, 1.2);
    for (int i = 0; i < 500; ++i) {
        // Half the samples in the dark linear branch (t < (6/29)^3 ~ 0.0089).
        const double scale = i % 2 ? 1.0 : 0.01;
        const Eigen::Vector3d xyz(scale * u(rng), scale * u(rng), scale * u(rng));
        const Eigen::Vector3d back = lab_to_xyz(xyz_to_lab(xyz, kD65White), kD65White);
        EXPECT_NEAR((back - xyz).cwiseAbs().maxCoeff(), 0.0, kTol) << xyz.transpose();
    }
}

TEST(Cielab, JacobianMatchesFiniteDifferences) {
    constexpr double k_h = 1e-6;
    constexpr double kRelTol = 1e-6;
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 200; ++i) {
        const double scale = i % 3 == 0 ? 0.005 : 1.0;  // a third in the linear branch
        const Eigen::Vector3d xyz(scale * u(rng) + 2 * k_h, scale * u(rng) + 2 * k_h,
                                  scale * u(rng) + 2 * k_h);
        const Eigen::Matrix3d j = lab_jacobian(xyz, kD65White);
        for (int c = 0; c < 3; ++c) {
            Eigen::Vector3d d = Eigen::Vector3d::Zero();
            d[c] = k_h;
            const Eigen::Vector3d fd =
                (xyz_to_lab(xyz + d, kD65White) - xyz_to_lab(xyz - d, kD65White)) / (2 * k_h);
            for (int r = 0; r < 3; ++r)
                EXPECT_NEAR(j(r, c), fd[r], kRelTol * (1.0 + std::abs(fd[r])))
                    << "xyz = " << xyz.transpose() << " d lab" << r << " / d xyz" << c;
        }
    }
}

TEST(Cielab, BatchEqualsSingle) {
    Eigen::MatrixX3d xyz(3, 3);
    xyz << 0.2, 0.3, 0.4, 0.001, 0.002, 0.0005, 0.9, 1.0, 1.1;
    const Eigen::MatrixX3d lab = xyz_to_lab_rows(xyz, kD65White);
    for (Eigen::Index i = 0; i < 3; ++i)
        EXPECT_EQ((lab.row(i).transpose() - xyz_to_lab(xyz.row(i).transpose(), kD65White)).norm(), 0.0);
}

TEST(Cielab, RejectsNonPositiveWhite) {
    EXPECT_THROW(xyz_to_lab(kD65White, Eigen::Vector3d(0.95, 0.0, 1.09)), std::invalid_argument);
    EXPECT_THROW(lab_to_xyz(Eigen::Vector3d(50, 0, 0), Eigen::Vector3d(-1, 1, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace skinspace
