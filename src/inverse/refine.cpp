#include "inverse/refine.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Dense>

#include "color/cielab.h"

namespace skinspace {

namespace {

// Converged when an accepted step gains less than this share of the cost. The colour term is
// matched long before: beyond it LM only creeps along the family of solutions towards the
// prior optimum (1e-9 -> 1e-5: same closure on 1000 typical tones, 1.6x the throughput).
constexpr double kGainTol = 1e-5;
// Closure stage: converged when a step gains less than this share of its cost (quadratic
// convergence of the colour match gains far more per step until it is exact).
constexpr double kClosureGainTol = 1e-3;
// The closure stage's iteration budget, in units of max_iterations: it runs only where the
// first fit left a colour error, often from a start at a bound (on the test table's full ranges
// 1x leaves 2 % of tones above 0.05 dE00, 2x 1 %).
constexpr int kClosureIterationFactor = 2;
constexpr int kPriorRows = 2 * kFitDims;  // per variable: pull to the centre, typical-range wall
constexpr int kRows = 3 + kPriorRows;
using Residual = Eigen::Matrix<double, kRows, 1>;
using Jacobian = Eigen::Matrix<double, kRows, kFitDims>;
using FreeMask = std::array<bool, kFitDims>;

// Variables of the first stage: melanin (axis 0), blood (axis 2), ln o.
constexpr FreeMask kStageOne = {true, false, true, false, false, true};
constexpr FreeMask kAll = {true, true, true, true, true, true};

struct Box {
    FitVector lo, hi, span, center, sqrt_w;
    FitVector typical_lo, typical_hi, sqrt_w_out;
};

// Distance of x outside [lo, hi] (signed; 0 inside).
inline double excess(double x, double lo, double hi) { return x < lo ? x - lo : (x > hi ? x - hi : 0.0); }

// scale multiplies the prior and wall terms of the cost (the closure stage: closure_prior_scale).
Box make_box(const ForwardMap& f, const FitPrior& prior, double scale = 1.0) {
    Box b;
    const double s = std::sqrt(scale);
    for (int d = 0; d < kParamCount; ++d) {
        b.lo[d] = f.u_min(d);
        b.hi[d] = f.u_max(d);
        b.span[d] = b.hi[d] - b.lo[d];
        b.center[d] = std::clamp(warp_forward(f.table().grid.axes[d].warp, prior.center_value[d]), b.lo[d], b.hi[d]);
        b.sqrt_w[d] = s * std::sqrt(prior.weight[d]);
        const Warp w = f.table().grid.axes[d].warp;
        b.typical_lo[d] = std::clamp(warp_forward(w, prior.typical_min[d]), b.lo[d], b.hi[d]);
        b.typical_hi[d] = std::clamp(warp_forward(w, prior.typical_max[d]), b.typical_lo[d], b.hi[d]);
        b.sqrt_w_out[d] = s * std::sqrt(prior.outside_weight);
    }
    b.lo[kParamCount] = prior.fit_occlusion ? std::log(prior.min_occlusion) : 0.0;
    b.hi[kParamCount] = 0;
    b.span[kParamCount] = 1;
    // A centre outside (0, 1] (or NaN) falls back to o = 1.
    double oc = prior.occlusion_center > 0 && prior.occlusion_center <= 1 ? prior.occlusion_center : 1.0;
    b.center[kParamCount] = std::clamp(std::log(oc), b.lo[kParamCount], 0.0);
    b.sqrt_w[kParamCount] = s * std::sqrt(prior.occlusion_weight);
    double tmin = prior.typical_min_occlusion > 0 ? prior.typical_min_occlusion : prior.min_occlusion;
    b.typical_lo[kParamCount] = std::clamp(std::log(tmin), b.lo[kParamCount], 0.0);
    b.typical_hi[kParamCount] = 0;
    b.sqrt_w_out[kParamCount] = s * std::sqrt(prior.outside_weight);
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
    for (int d = 0; d < kFitDims; ++d) {
        r[3 + d] = b.sqrt_w[d] * (x[d] - b.center[d]) / b.span[d];
        r[3 + kFitDims + d] = b.sqrt_w_out[d] * excess(x[d], b.typical_lo[d], b.typical_hi[d]) / b.span[d];
    }
    if (J) {
        Eigen::Matrix3d L = lab_jacobian(xyz, f.white_xyz());
        J->setZero();
        J->block<3, kParamCount>(0, 0) = L * (o * dx_du);
        J->block<3, 1>(0, kParamCount) = L * xyz;  // d(o X)/d ln o = o X
        for (int d = 0; d < kFitDims; ++d) {
            (*J)(3 + d, d) = b.sqrt_w[d] / b.span[d];
            if (excess(x[d], b.typical_lo[d], b.typical_hi[d]) != 0)
                (*J)(3 + kFitDims + d, d) = b.sqrt_w_out[d] / b.span[d];
        }
    }
    return r.squaredNorm();
}

// Solves M s = rhs for a symmetric positive definite 6 x 6 M (the damped normal matrix:
// J^T J plus a positive diagonal) by an unrolled Cholesky; false if M is not positive definite
// to working precision (the caller then damps more).
bool cholesky_solve(const Eigen::Matrix<double, kFitDims, kFitDims>& M, const FitVector& rhs, FitVector& s) {
    double L[kFitDims][kFitDims] = {};
    for (int i = 0; i < kFitDims; ++i) {
        for (int j = 0; j <= i; ++j) {
            double v = M(i, j);
            for (int k = 0; k < j; ++k) v -= L[i][k] * L[j][k];
            if (i == j) {
                if (!(v > 0)) return false;
                L[i][i] = std::sqrt(v);
            } else {
                L[i][j] = v / L[j][j];
            }
        }
    }
    double y[kFitDims];
    for (int i = 0; i < kFitDims; ++i) {
        double v = rhs[i];
        for (int k = 0; k < i; ++k) v -= L[i][k] * y[k];
        y[i] = v / L[i][i];
    }
    for (int i = kFitDims - 1; i >= 0; --i) {
        double v = y[i];
        for (int k = i + 1; k < kFitDims; ++k) v -= L[k][i] * s[k];
        s[i] = v / L[i][i];
    }
    return true;
}

// LM over the variables in `free` (the others stay at res.x); res holds the start on entry.
// gain_tol: converged when an accepted step gains less than gain_tol * (gain_floor + cost).
void lm(const ForwardMap& f, const Box& b, const Eigen::Vector3d& target, const FreeMask& free,
        int max_iterations, FitResult& res, double gain_tol = kGainTol, double gain_floor = 1.0) {
    Residual r, r_new;
    Jacobian J, J_new;
    Eigen::Vector3d lab_new;
    res.cost = evaluate(f, b, target, res.x, r, &J, res.lab);
    // Damping of Nielsen (1999): lambda follows the gain ratio, nu doubles on each rejection.
    double lambda = 1e-4, nu = 2;
    for (int it = 0; it < max_iterations; ++it) {
        ++res.iterations;
        // lazyProduct: a 15-row product would otherwise take Eigen's blocked (GEMM) path.
        FitVector g = J.transpose().lazyProduct(r);
        Eigen::Matrix<double, kFitDims, kFitDims> A = J.transpose().lazyProduct(J);
        // Freeze variables not in this stage, and those pinned at a bound with the descent
        // direction pointing out of the box.
        FreeMask frozen{};
        for (int d = 0; d < kFitDims; ++d)
            frozen[d] = !free[d] || (res.x[d] <= b.lo[d] && g[d] > 0) || (res.x[d] >= b.hi[d] && g[d] < 0);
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
            FitVector sol;
            if (!cholesky_solve(M, rhs, sol)) {
                lambda *= nu;
                nu *= 2;
                continue;
            }
            FitVector x_new = (res.x + sol).cwiseMax(b.lo).cwiseMin(b.hi);
            FitVector step = x_new - res.x;  // after projection into the box
            double c_new = evaluate(f, b, target, x_new, r_new, &J_new, lab_new);
            // Decrease predicted by the linear model |r + J s|^2.
            double predicted = -(2 * g.dot(step) + step.dot(A * step));
            if (std::isfinite(c_new) && c_new < res.cost) {
                double gain = res.cost - c_new;
                double rho = predicted > 0 ? gain / predicted : 0;
                res.x = x_new;
                res.cost = c_new;
                r = r_new;
                J = J_new;
                res.lab = lab_new;
                double t = 2 * rho - 1;
                lambda *= std::max(1.0 / 3, 1 - t * t * t);
                lambda = std::max(lambda, 1e-12);
                nu = 2;
                accepted = true;
                // Converged: the cost no longer moves at the 1e-9 relative level, or the step
                // is below 1e-7 of a warped axis (far below a table cell, ~0.05-0.1).
                if (gain < gain_tol * (gain_floor + res.cost) || step.cwiseAbs().maxCoeff() < 1e-7) return;
                break;
            }
            lambda *= nu;
            nu *= 2;
        }
        if (!accepted) return;
    }
}

}  // namespace

FitVector prior_center(const ForwardMap& f, const FitPrior& prior) { return make_box(f, prior).center; }

namespace {
double box_prior_cost(const Box& b, const FitVector& x) {
    double c = 0;
    for (int d = 0; d < kFitDims; ++d) {
        double t = b.sqrt_w[d] * (x[d] - b.center[d]) / b.span[d];
        double e = b.sqrt_w_out[d] * excess(x[d], b.typical_lo[d], b.typical_hi[d]) / b.span[d];
        c += t * t + e * e;
    }
    return c;
}

// FitResult::cost of a fit under `prior` (b = make_box(prior)): closure first, then the prior.
double closure_first_cost(const Box& b, const FitPrior& prior, const Eigen::Vector3d& target, const FitResult& res) {
    const double scale = prior.closure_prior_scale > 0 && prior.closure_prior_scale <= 1 ? prior.closure_prior_scale : 1.0;
    const double d2 = (res.lab - target).squaredNorm();
    const double tol2 = scale < 1 ? prior.closure_de76 * prior.closure_de76 : 0.0;
    return std::max(d2 - tol2, 0.0) / scale + box_prior_cost(b, res.x);
}

// x0 clamped into the box, a non-finite coordinate replaced by the prior centre.
FitVector start_in_box(const Box& b, const FitVector& x0) {
    FitVector x = x0.cwiseMax(b.lo).cwiseMin(b.hi);
    for (int d = 0; d < kFitDims; ++d)
        if (!std::isfinite(x[d])) x[d] = b.center[d];
    return x;
}
}  // namespace

double prior_cost(const ForwardMap& f, const FitPrior& prior, const FitVector& x) {
    return box_prior_cost(make_box(f, prior), x);
}

FitResult refine_fit(const ForwardMap& f, const Eigen::Vector3d& target, const FitVector& x0,
                     const FitPrior& prior, int max_iterations) {
    Box b = make_box(f, prior);
    FitResult res;
    res.x = start_in_box(b, x0);
    if (prior.staged) {
        // Each stage gets the full budget: the first is cheap to converge (3 unknowns).
        lm(f, b, target, kStageOne, max_iterations, res);
        // The second stage only where the first left a colour error to remove: elsewhere it
        // would trade the typical values of the other three against the occlusion prior
        // alone, which the data cannot arbitrate.
        if ((res.lab - target).norm() > prior.stage_two_de76) lm(f, b, target, kAll, max_iterations, res);
    } else {
        lm(f, b, target, kAll, max_iterations, res);
    }
    // Closure stage: the prior-weighted fit traded some colour for plausibility (the wall and
    // the anchor pull harder than the colour's slope where the exact solutions lie outside the
    // typical box). Continue from there with the prior and wall scaled by closure_prior_scale:
    // the colour term now dominates, and with LM's Marquardt damping (scaled by the colour
    // curvature) the step is the nearest exact solution to the stage-one point, so the prior's
    // choice along the family is kept and only the colour is corrected. Where no exact solution
    // exists (out of gamut), this is the nearest colour the model makes in CIELAB (dE76) within
    // the table's box, the tiny prior breaking ties.
    const double scale = prior.closure_prior_scale > 0 && prior.closure_prior_scale <= 1 ? prior.closure_prior_scale : 1.0;
    if (scale < 1 && (res.lab - target).norm() > prior.closure_de76) {
        Box bc = make_box(f, prior, scale);
        // Converged when a step gains < 1e-3 of the (now colour-dominated) cost: no absolute
        // floor, since the scaled cost is small by construction.
        lm(f, bc, target, kAll, kClosureIterationFactor * max_iterations, res, kClosureGainTol, 0.0);
    }
    // The reported cost ranks fits closure first (the closure stage's objective, unscaled):
    // |dLab|^2 / scale + prior, with colour errors below closure_de76 counted as exact, so that
    // among fits that close, the prior alone chooses (not noise-level differences in closure,
    // which would make the RGB cache's continuation hop between solution families).
    // Callers compare fits of one colour by it.
    res.cost = closure_first_cost(b, prior, target, res);
    return res;
}

FitResult nearest_fit(const ForwardMap& f, const Eigen::Vector3d& target, const FitVector& x0,
                      const FitPrior& prior, double weight, int max_iterations) {
    const Box prior_box = make_box(f, prior);
    Box b = prior_box;
    FitResult res;
    res.x = start_in_box(b, x0);
    b.center = res.x;
    b.sqrt_w.setConstant(std::sqrt(std::max(weight, 0.0)));
    b.sqrt_w_out.setZero();
    // The closure stage's convergence test and budget (a tighter test, 1e-6 or 1e-10, changes
    // neither the continuity nor the closure of continuity_tool's pairs).
    lm(f, b, target, kAll, kClosureIterationFactor * max_iterations, res, kClosureGainTol, 0.0);
    res.cost = closure_first_cost(prior_box, prior, target, res);
    return res;
}

}  // namespace skinspace
