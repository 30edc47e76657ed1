#pragma once
// Bounded Levenberg-Marquardt fit of (warped parameters u, ln occlusion) to a target colour
// through the forward map: minimises
//     |Lab(o * XYZ(u)) - Lab_target|^2                                   (dE76^2, smooth)
//   + sum_d w_d ((u_d - c_d) / span_d)^2 + w_o (ln o - ln o_c)^2         (the prior)
//   + sum_d w_out (dist(u_d, typical range) / span_d)^2                  (typical-skin wall)
// over the box u in [u_min, u_max], ln o in [ln o_min, 0].
//
// The prior. rgb = o * albedo(p) has six unknowns for three numbers, so colours are matched by
// a 3-D family of solutions. The prior picks one. InverseMap centres it per colour on the
// colour's posterior mean (posterior_start.h, InverseMap::prior_for) with its anchor weights;
// the fixed centre described here is what colours without a posterior (outside typical skin)
// and direct callers of refine_fit get. It pulls every parameter towards the centre
// of typical skin (MODEL.md), a Gaussian in the warped axes, and walls off the outside of the
// typical ranges. Melanin darkening and occlusion are split by chromaticity (melanin darkens
// blue far more than red; occlusion is grey): with eumelanin ratio, oxygenation and thickness
// held near typical values, melanin, blood and o are three unknowns for three numbers. The
// occlusion term w_o (occlusion_weight) pulls ln o towards ln occlusion_center for the cases
// the chromaticity leaves ambiguous. occlusion_center 0.8 (not 1) is the compromise measured
// with inverse_closure_tool on lut/default.h5 (issue 4 closing note): towards 1 it favours
// unoccluded input (o = 1: melanin error median 8 % at centre 1 vs 20 % at 0.8), towards the
// middle of o ~ U[0.3, 1] it favours occluded input (|o error| 0.10 vs 0.08).
// Weights are in dE^2 per full axis span (per unit ln o for w_o), so with the defaults a match
// of the colour always dominates (a prior pull of ~1 dE^2 against colour slopes of ~50 dE per
// span costs < 0.02 dE) and the prior only chooses along the family. Where no member of the
// family matches the colour (lips, veins, out-of-gamut input), the colour term keeps pulling
// and the parameters leave the typical corner as far as the residual demands.
//
// Staged fit (FitPrior::staged, default on): first melanin, blood and ln o alone, the other
// three held at their start values (InverseMap starts them at the prior centre); then all six
// from there. The first stage is square and well conditioned, so from nearby starts it lands
// on the same solution, and the second stage needs few iterations. It does not make the
// inverse continuous where two separate solution families match a colour (light skin with
// occlusion vs darker skin at o = 1; issue 4 ramp): the lower cost wins there, and the winner
// can switch between neighbouring colours.
//
// Closure stage (closure_de76, closure_prior_scale): where the prior-weighted fit leaves a colour
// error (exact solutions outside the typical box, where the wall and the anchor trade closure
// for plausibility: issue 13), the fit continues with the prior and wall scaled down, from the
// stage-one point: the colour is matched by the nearest exact solution (LM with Marquardt
// scaling), so the prior still chooses along the family but never trades closure. Out of gamut
// it gives the nearest colour the model makes in CIELAB (dE76) within the table's box.
//
// Bounds: projected steps, with variables at a bound whose gradient points outwards frozen
// for that step, so an iterate never leaves the box (a test checks it). A non-finite start
// coordinate is replaced by the prior centre.
// Pure function of its inputs; thread-safe; no heap allocation.
#include <array>

#include <Eigen/Core>

#include "forward/forward_map.h"

namespace skinspace {

constexpr int kFitDims = kParamCount + 1;  // u (5) and ln o
using FitVector = Eigen::Matrix<double, kFitDims, 1>;

struct FitPrior {
    std::array<double, kParamCount> center_value = kTypicalSkinCenter;  // natural units
    std::array<double, kParamCount> weight = {0.3, 0.3, 0.3, 0.3, 0.3};            // dE^2 per span^2
    double occlusion_weight = 0.1;   // dE^2 per (ln o - ln occlusion_center)^2
    double occlusion_center = 0.8;   // o the prior pulls towards, in (0, 1]
    double min_occlusion = 1e-3;     // lower bound of o
    bool fit_occlusion = true;       // false: o fixed at 1
    bool staged = true;              // melanin, blood, o first (see above)
    double stage_two_de76 = 0.0;     // staged: second stage only if stage one left more (dE76)
    // Typical skin (MODEL.md) and the wall around it: outside [typical_min, typical_max] the
    // cost grows by outside_weight (dE^2 per span^2) times the squared distance out, so a
    // solution leaves the typical corner only where the colour cannot be matched inside it.
    std::array<double, kParamCount> typical_min = kTypicalSkinMin;
    std::array<double, kParamCount> typical_max = kTypicalSkinMax;
    double typical_min_occlusion = 0.1;
    double outside_weight = 30;
    // Closure stage (refine_fit): when the fit above leaves a colour error above closure_de76
    // (CIELAB dE76), it continues with the prior and wall scaled by closure_prior_scale (cost),
    // so that it closes on every colour the model can make; 1 turns the stage off.
    // 1e-4: the colour then outweighs a full-span move of the prior (~1 dE^2) by 1e4, i.e. the
    // prior can hold back at most ~0.01 dE. 0.002 dE76 (~0.001-0.002 dE00): below the table's
    // interpolation error, so typical tones, which stage one already closes, pay nothing.
    double closure_de76 = 0.002;
    double closure_prior_scale = 1e-4;
};

struct FitResult {
    FitVector x = FitVector::Zero();
    Eigen::Vector3d lab = Eigen::Vector3d::Zero();  // of the fitted colour
    // Closure first: max(|Lab - target|^2 - closure_de76^2, 0) / closure_prior_scale +
    // prior_cost(x) (dE^2): of two fits of a colour, the one that matches it better wins unless
    // both match within closure_de76; then the prior chooses. (closure_prior_scale 1: the plain
    // |Lab - target|^2 + prior_cost(x).)
    double cost = 0;
    int iterations = 0;
};

// The prior's centre in fit coordinates (warped, ln o), clamped into the box.
FitVector prior_center(const ForwardMap& forward, const FitPrior& prior);
// The prior term of the cost at x (dE^2).
double prior_cost(const ForwardMap& forward, const FitPrior& prior, const FitVector& x);

FitResult refine_fit(const ForwardMap& forward, const Eigen::Vector3d& lab_target, const FitVector& x0,
                     const FitPrior& prior, int max_iterations = 30);

// The exact solution nearest a start (the RGB cache's refit, issue 13 continuity): minimises
//     |Lab(o * XYZ(u)) - Lab_target|^2 + weight * sum_d ((x_d - x0_d) / span_d)^2
// over the same box, unstaged, with no prior centre and no typical-skin wall: a Tikhonov term
// around x0 instead of the prior. Where x0 is a continuous function of the colour (the cache's
// start, rgb_cache.h family_start, within one family of corners) so is this fit, wherever the colour term is locally convex around the
// family: it moves x0 onto the family by the shortest (span-scaled) step, where the prior fit
// picks the family's most probable member, which can jump between neighbouring colours (two
// members of near-equal cost). weight: dE^2 per span^2 (per unit ln o); at colour slopes of
// >= 5 dE per span (near black) a step of 0.2 span leaves a colour error of ~weight * 0.04 dE.
// Out of gamut: the nearest colour the model makes in CIELAB (dE76), the weight breaking ties
// towards x0. `prior` gives the box (min_occlusion, fit_occlusion) and the reported cost
// (FitResult::cost, as refine_fit's, so the two compare).
FitResult nearest_fit(const ForwardMap& forward, const Eigen::Vector3d& lab_target, const FitVector& x0,
                      const FitPrior& prior, double weight, int max_iterations = 30);

}  // namespace skinspace
