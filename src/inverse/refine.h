#pragma once
// Bounded Levenberg-Marquardt fit of (warped parameters u, ln occlusion) to a target colour
// through the forward map: minimises
//     |Lab(o * XYZ(u)) - Lab_target|^2                                   (dE76^2, smooth)
//   + sum_d w_d ((u_d - c_d) / span_d)^2 + w_o (ln o)^2                  (the prior)
// over the box u in [u_min, u_max], ln o in [ln o_min, 0].
//
// The prior. rgb = o * albedo(p) has six unknowns for three numbers, so colours are matched by
// a 3-D family of solutions. The prior picks one: it pulls eumelanin ratio, oxygenation and
// thickness (the parameters that change the colour least) towards typical skin (MODEL.md),
// leaving melanin, blood and occlusion to be fixed by the colour. Melanin darkening and
// occlusion are then split by chromaticity (melanin darkens blue far more than red; occlusion
// is grey); w_o (occlusion_weight) adds a pull towards o = 1 for the cases the chromaticity
// leaves ambiguous. Weights are in dE^2 per full axis span, so with the defaults a match of the
// colour always dominates and the prior only chooses along the family.
//
// Bounds: projected steps, with variables at a bound whose gradient points outwards frozen
// for that step, so an iterate never leaves the box (a test checks it).
// Pure function of its inputs; thread-safe.
#include <array>

#include <Eigen/Core>

#include "forward/forward_map.h"

namespace skinspace {

constexpr int kFitDims = kParamCount + 1;  // u (5) and ln o
using FitVector = Eigen::Matrix<double, kFitDims, 1>;

struct FitPrior {
    std::array<double, kParamCount> center_value = {0.1, 0.74, 0.02, 0.75, 120};  // natural units
    std::array<double, kParamCount> weight = {1e-3, 1.0, 1e-3, 1.0, 1.0};         // dE^2 per span^2
    double occlusion_weight = 0.1;   // dE^2 per (ln o)^2
    double min_occlusion = 1e-3;     // lower bound of o
    bool fit_occlusion = true;       // false: o fixed at 1
};

struct FitResult {
    FitVector x = FitVector::Zero();
    Eigen::Vector3d lab = Eigen::Vector3d::Zero();  // of the fitted colour
    double cost = 0;
    int iterations = 0;
};

FitResult refine_fit(const ForwardMap& forward, const Eigen::Vector3d& lab_target, const FitVector& x0,
                     const FitPrior& prior, int max_iterations = 30);

}  // namespace skinspace
