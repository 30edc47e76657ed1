#pragma once
// CIE 1976 L*a*b* (CIE 15:2004 section 8.2.1) relative to a white XYZ (use
// ColorMatcher::white_xyz(): the white of the same illuminant and observer). XYZ with Y = 1 for
// the white; L* in 0..100 for 0 <= Y <= Yn.
//
// f(t) = t^(1/3) for t > (6/29)^3, else t / (3 (6/29)^2) + 4/29 (the exact CIE fractions, so f
// and its inverse are continuous at the break). Negative X, Y or Z use the linear branch, so
// the maps stay defined, monotonic and invertible for out-of-gamut input.
//
// Pure functions, thread-safe. Throws std::invalid_argument when a white component is not
// positive and finite.
#include <Eigen/Core>

namespace skinspace {

Eigen::Vector3d xyz_to_lab(const Eigen::Vector3d& xyz, const Eigen::Vector3d& white_xyz);
Eigen::Vector3d lab_to_xyz(const Eigen::Vector3d& lab, const Eigen::Vector3d& white_xyz);

// Jacobian d(L*, a*, b*) / d(X, Y, Z) at xyz (row i = d lab_i, column j = d xyz_j). Exact
// derivative of the piecewise f; at the break point the cube-root branch's slope is used
// (both branches have the same slope there, by construction).
Eigen::Matrix3d lab_jacobian(const Eigen::Vector3d& xyz, const Eigen::Vector3d& white_xyz);

// Batch: one colour per row.
Eigen::MatrixX3d xyz_to_lab_rows(const Eigen::Ref<const Eigen::MatrixX3d>& xyz_rows,
                                 const Eigen::Vector3d& white_xyz);

}  // namespace skinspace
