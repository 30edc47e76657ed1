#include "color/cielab.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace skinspace {
namespace {

constexpr double kDelta = 6.0 / 29.0;
constexpr double kEps = kDelta * kDelta * kDelta;  // (6/29)^3 = 216/24389

double f(double t) { return t > kEps ? std::cbrt(t) : t / (3.0 * kDelta * kDelta) + 4.0 / 29.0; }
double f_inv(double u) { return u > kDelta ? u * u * u : 3.0 * kDelta * kDelta * (u - 4.0 / 29.0); }
double f_prime(double t) {
    if (t > kEps) {
        const double c = std::cbrt(t);
        return 1.0 / (3.0 * c * c);
    }
    return 1.0 / (3.0 * kDelta * kDelta);
}

void check_white(const Eigen::Vector3d& w) {
    for (int i = 0; i < 3; ++i)
        if (!(w[i] > 0.0) || !std::isfinite(w[i]))
            throw std::invalid_argument("CIELAB: white XYZ component " + std::to_string(i) + " = " +
                                        std::to_string(w[i]) +
                                        " must be positive and finite (use ColorMatcher::white_xyz())");
}

}  // namespace

Eigen::Vector3d xyz_to_lab(const Eigen::Vector3d& xyz, const Eigen::Vector3d& white_xyz) {
    check_white(white_xyz);
    const double fx = f(xyz.x() / white_xyz.x());
    const double fy = f(xyz.y() / white_xyz.y());
    const double fz = f(xyz.z() / white_xyz.z());
    return {116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)};
}

Eigen::Vector3d lab_to_xyz(const Eigen::Vector3d& lab, const Eigen::Vector3d& white_xyz) {
    check_white(white_xyz);
    const double fy = (lab.x() + 16.0) / 116.0;
    const double fx = fy + lab.y() / 500.0;
    const double fz = fy - lab.z() / 200.0;
    return {white_xyz.x() * f_inv(fx), white_xyz.y() * f_inv(fy), white_xyz.z() * f_inv(fz)};
}

Eigen::Matrix3d lab_jacobian(const Eigen::Vector3d& xyz, const Eigen::Vector3d& white_xyz) {
    check_white(white_xyz);
    const double dx = f_prime(xyz.x() / white_xyz.x()) / white_xyz.x();
    const double dy = f_prime(xyz.y() / white_xyz.y()) / white_xyz.y();
    const double dz = f_prime(xyz.z() / white_xyz.z()) / white_xyz.z();
    Eigen::Matrix3d j;
    j << 0.0, 116.0 * dy, 0.0,
         500.0 * dx, -500.0 * dy, 0.0,
         0.0, 200.0 * dy, -200.0 * dz;
    return j;
}

Eigen::MatrixX3d xyz_to_lab_rows(const Eigen::Ref<const Eigen::MatrixX3d>& xyz_rows,
                                 const Eigen::Vector3d& white_xyz) {
    check_white(white_xyz);
    Eigen::MatrixX3d out(xyz_rows.rows(), 3);
    for (Eigen::Index i = 0; i < xyz_rows.rows(); ++i)
        out.row(i) = xyz_to_lab(xyz_rows.row(i).transpose(), white_xyz).transpose();
    return out;
}

}  // namespace skinspace
