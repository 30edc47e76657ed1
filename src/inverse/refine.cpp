#include "inverse/refine.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "color/cielab.h"

namespace skinspace {

namespace {

constexpr int kPriorRows = kFitDims;  // one per variable
constexpr int kRows = 3 + kPriorRows;
using Residual = Eigen::Matrix<double, kRows, 1>;
using Jacobian = Eigen::Matrix<double, kRows, kFitDims>;

struct Box {
    FitVector lo, hi, span, center, sqrt_w;
};

Box make_box(const ForwardMap& f, const FitPrior& prior) {
    Box b;
    for (int d = 0; d < kParamCount; ++d) {
        b.lo[d] = f.u_min(d);
        b.hi[d] = f.u_max(d);
        b.span[d] = b.hi[d] - b.lo[d];
        b.center[d] = std::clamp(warp_forward(f.table().grid.axes[d].warp, prior.center_value[d]), b.lo[d], b.hi[d]);
        b.sqrt_w[d] = std::sqrt(prior.weight[d]);
    }
    b.lo[kParamCount] = prior.fit_occlusion ? std::log(prior.min_occlusion) : 0.0;
    b.hi[kParamCount] = 0;
    b.span[kParamCount] = 1;
    b.center[kParamCount] = 0;
    b.sqrt_w[kParamCount] = std::sqrt(prior.occlusion_weight);
    return b;
}

double evaluate(const ForwardMap& f, const Box& b, const Eigen::Vector3d& target, const FitVector& x,
                Residual& r, Jacobian* J, Eigen::Vector3d& lab) {
    WarpedParams u;
    for (int d = 0; d < kParamCount; ++d) u[d] = x[d];
    Eigen::Matrix<double, 3, kParamCount> dx_du;
    Eigen::Vector3d albedo = f.xyz_warped(u, J ? &dx_du : nullptr);
    double o = std::exp(x[kParamCount]);
    Eigen::Vector3d xyz = o * albedo;
    lab = xyz_to_lab(xyz, f.white_xyz());
    r.head<3>() = lab - target;
    for (int d = 0; d < kFitDims; ++d) r[3 + d] = b.sqrt_w[d] * (x[d] - b.center[d]) / b.span[d];
    if (J) {
        Eigen::Matrix3d L = lab_jacobian(xyz, f.white_xyz());
        J->setZero();
        J->block<3, kParamCount>(0, 0) = L * (o * dx_du);
        J->block<3, 1>(0, kParamCount) = L * xyz;  // d(o X)/d ln o = o X
        for (int d = 0; d < kFitDims; ++d) (*J)(3 + d, d) = b.sqrt_w[d] / b.span[d];
    }
    return r.squaredNorm();
}

}  // namespace

FitResult refine_fit(const ForwardMap& f, const Eigen::Vector3d& target, const FitVector& x0,
                     const FitPrior& prior, int max_iterations) {
    Box b = make_box(f, prior);
    FitResult res;
    res.x = x0.cwiseMax(b.lo).cwiseMin(b.hi);
    for (int d = 0; d < kFitDims; ++d)
        if (!std::isfinite(res.x[d])) res.x[d] = b.center[d];
    Residual r;
    Jacobian J;
    res.cost = evaluate(f, b, target, res.x, r, &J, res.lab);
    double lambda = 1e-3;
    for (int it = 0; it < max_iterations; ++it) {
        res.iterations = it + 1;
        FitVector g = J.transpose() * r;
        Eigen::Matrix<double, kFitDims, kFitDims> A = J.transpose() * J;
        // Freeze variables pinned at a bound with the descent direction pointing out of the box.
        std::array<bool, kFitDims> frozen{};
        for (int d = 0; d < kFitDims; ++d)
            frozen[d] = (res.x[d] <= b.lo[d] && g[d] > 0) || (res.x[d] >= b.hi[d] && g[d] < 0);
        bool accepted = false;
        while (lambda < 1e10) {
            Eigen::Matrix<double, kFitDims, kFitDims> M = A;
            FitVector rhs = -g;
            for (int d = 0; d < kFitDims; ++d) {
                // Marquardt scaling, floored so a flat direction still gets a finite step.
                M(d, d) += lambda * std::max(A(d, d), 1e-9);
                if (frozen[d]) {
                    M.row(d).setZero();
                    M.col(d).setZero();
                    M(d, d) = 1;
                    rhs[d] = 0;
                }
            }
            FitVector step = M.ldlt().solve(rhs);
            FitVector x_new = (res.x + step).cwiseMax(b.lo).cwiseMin(b.hi);
            Residual r_new;
            Eigen::Vector3d lab_new;
            double c_new = evaluate(f, b, target, x_new, r_new, nullptr, lab_new);
            if (std::isfinite(c_new) && c_new < res.cost) {
                double gain = res.cost - c_new;
                res.x = x_new;
                res.cost = evaluate(f, b, target, res.x, r, &J, res.lab);
                lambda = std::max(lambda / 3, 1e-9);
                accepted = true;
                // Converged: the cost no longer moves at the 1e-10 dE^2 level.
                if (gain < 1e-10 * (1 + res.cost)) return res;
                break;
            }
            lambda *= 4;
        }
        if (!accepted) break;
    }
    return res;
}

}  // namespace skinspace
