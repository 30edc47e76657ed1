#include "color/srgb.h"

#include <Eigen/LU>
#include <cmath>

namespace skinspace {

// Computed by ColorMatcher from config/data (D65 column, CIE 1931 2-degree, 5 nm rule);
// test ColorMatcher.SrgbWhiteConstantMatchesTables guards it.
// A function-local static, not a namespace-scope global, so that other translation units' static
// initialisers can use the matrices safely.
const Eigen::Vector3d& srgb_white_xyz() {
    static const Eigen::Vector3d white(0.9504296694021496, 1.0, 1.0888005470297513);
    return white;
}

Eigen::Matrix3d rgb_to_xyz_matrix(const Eigen::Vector2d& red_xy, const Eigen::Vector2d& green_xy,
                                  const Eigen::Vector2d& blue_xy, const Eigen::Vector3d& white_xyz) {
    auto xyz_of = [](const Eigen::Vector2d& c) {
        return Eigen::Vector3d(c.x() / c.y(), 1.0, (1.0 - c.x() - c.y()) / c.y());
    };
    Eigen::Matrix3d p;
    p.col(0) = xyz_of(red_xy);
    p.col(1) = xyz_of(green_xy);
    p.col(2) = xyz_of(blue_xy);
    const Eigen::Vector3d scale = p.inverse() * white_xyz;
    return p * scale.asDiagonal();
}

const Eigen::Matrix3d& linear_srgb_to_xyz_matrix() {
    static const Eigen::Matrix3d m = rgb_to_xyz_matrix({0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06},
                                                       srgb_white_xyz());
    return m;
}

const Eigen::Matrix3d& xyz_to_linear_srgb_matrix() {
    static const Eigen::Matrix3d m = linear_srgb_to_xyz_matrix().inverse();
    return m;
}

Eigen::MatrixX3d xyz_to_linear_srgb_rows(const Eigen::Ref<const Eigen::MatrixX3d>& xyz_rows) {
    return xyz_rows * xyz_to_linear_srgb_matrix().transpose();
}

Eigen::MatrixX3d linear_srgb_to_xyz_rows(const Eigen::Ref<const Eigen::MatrixX3d>& rgb_rows) {
    return rgb_rows * linear_srgb_to_xyz_matrix().transpose();
}

double srgb_encode(double linear) {
    const double a = std::abs(linear);
    // 0.0031308 and 12.92 are the IEC 61966-2-1 breakpoint and slope.
    const double e = a <= 0.0031308 ? 12.92 * a : 1.055 * std::pow(a, 1.0 / 2.4) - 0.055;
    return std::copysign(e, linear);
}

double srgb_decode(double encoded) {
    const double a = std::abs(encoded);
    const double l = a <= 0.04045 ? a / 12.92 : std::pow((a + 0.055) / 1.055, 2.4);
    return std::copysign(l, encoded);
}

}  // namespace skinspace
