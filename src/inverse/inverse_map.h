#pragma once
// InverseMap: linear sRGB albedo (Rec.709 primaries, D65; the working space) -> the five skin
// parameters and an occlusion o in (0, 1] with rgb = o * albedo(params).
//
// Pipeline per colour:
//   1. start and anchor: the posterior mean of (u, ln o) given the colour under the typical-skin
//      prior (posterior_start.h: u uniform over the typical box, o = 1 with probability
//      options.posterior.unoccluded_fraction, else o ~ U[occlusion_min, 1]), looked up in a
//      lattice over chromaticity and brightness. The fit's prior is then centred on that mean
//      (anchor_weight, anchor_occlusion_weight): of the 3-D family of (p, o) that match the
//      colour it picks the member nearest the posterior mean, so the split of darkening
//      between melanin and occlusion follows the prior's odds rather than a fixed centre.
//      Colours the typical prior cannot explain (lips, veins, out-of-gamut input) have no
//      posterior; they start from a 64 x 64 melanin x blood grid at the prior's centre
//      (nearest chromaticity, least cost with the closed-form grey factor) under
//      options.prior;
//   2. bounded Levenberg-Marquardt through the ForwardMap (refine.h) minimising the perceptual
//      error plus that prior (prior_for(): the same cost for every fit of the colour);
//   3. fallback, when that leaves more than fallback_de00 (dE00): exact kNN (KnnIndex) over the
//      table's node colours in `knn_space` (chroma by default; linear_rgb, log_rgb and lab
//      enter each node at every occlusion level o * albedo, o in occlusion_levels; the
//      comparison is in the closing note of issue 4, measured with inverse_closure_tool); of
//      the k neighbours the one of least cost (as in 1) starts an unstaged fit under the same
//      prior, and the lower final cost wins.
// Measured on lut/default.h5 (issue 13, inverse_closure_tool): closure on typical tones median
// 0.0001 dE00, p99 0.002; over the full table ranges and off the typical box p99 <= 0.003
// (o = 1 and o ~ U[0.3, 1]); o ~ U[0.3, 1] on typical tones: median |o_est - o| 0.070 against
// a Bayes floor of 0.058 for RGB input (tools/bench/occlusion_floor_tool), melanin relative
// error 0.131 (0.070 / 0.132 before the closure stage).
// Output: parameters, occlusion, residual CIEDE2000 between the fitted and the input colour,
// in_gamut = (input valid and residual < in_gamut_de00), and per-parameter uncertainty (natural
// units): where the colour has a posterior and the anchored fit holds, the posterior standard
// deviation (half the width of the mean +- sd interval mapped from the warped axis): how far the
// parameter ranges over the family of solutions that match the colour, under the prior.
// Elsewhere the spread (weighted standard deviation) of the k nearest table nodes, each with its
// best grey factor o* = clamp(Y_input / Y_node, o_min, 1), weighted by
// exp(-dE00^2 / (2 uncertainty_de00^2)). Where melanin and occlusion trade off, both spreads
// are large.
//
// Bad input: any channel NaN / Inf -> prior centre, o = 1, residual = kInvalidResidual (finite),
// in_gamut 0. Negative or zero channels are fitted (floored at 1e-6 for the kNN feature) but
// in_gamut is 0. Never throws for a colour; the fit is bounded, so it never leaves the ranges.
//
// Thread-safety: immutable after construction; invert() is const and safe from any number of
// threads (see KnnIndex). invert_batch() inverts each distinct colour (exact float bits; a
// texture has far fewer distinct colours than pixels) once, OpenMP over the distinct colours,
// and copies the result to the repeats.
// Throws (constructor): std::invalid_argument for bad options (k < 1, empty occlusion levels,
// levels outside (0, 1]).
#include <array>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "forward/forward_map.h"
#include "inverse/knn_index.h"
#include "inverse/posterior_start.h"
#include "inverse/refine.h"

namespace skinspace {

enum class KnnSpace { linear_rgb, log_rgb, lab, chroma };
// "linear_rgb" | "log_rgb" | "lab" | "chroma"
KnnSpace parse_knn_space(const std::string& name);
const char* knn_space_name(KnnSpace s);

// Which prior chooses within a colour's family of solutions: the table's (the [skin_prior] of
// the model it was baked from, config/skin_prior.h: where measured skin lies in that model;
// MODEL.md's typical box when the model has none) or the typical box always.
enum class PriorSource { table, typical };
// "table" | "typical"; throws std::invalid_argument naming the choices.
PriorSource parse_prior_source(const std::string& name);
const char* prior_source_name(PriorSource s);

constexpr double kInvalidResidual = 1000.0;
// Bumped whenever the inverse's results change for the same options (2: posterior start;
// 3: closure stage and closure-first cost, refine.h).
constexpr int kInverseAlgorithmVersion = 3;  // residual reported for a non-finite input

struct InverseOptions {
    KnnSpace knn_space = KnnSpace::chroma;
    int k = 8;
    std::vector<double> occlusion_levels = {1.0, 0.8, 0.64, 0.5, 0.4, 0.3};
    FitPrior prior;
    int max_iterations = 8;  // per stage of the fit (closure p99 0.06 at 12, 0.12 at 6; cost ~linear)
    double in_gamut_de00 = 1.0;
    // When the fit from the start grid leaves more than this (dE00), it is redone from the best
    // table node and the lower cost kept. 0.05 (was 0.3): the closure p99 target of issue 13;
    // on the test table's full ranges 0.3 leaves closure p99 at 0.06, 0.05 at < 0.05
    // (tests/inverse/inverse_closure_test.cpp).
    double fallback_de00 = 0.05;
    bool uncertainty = true;
    double uncertainty_de00 = 1.0;
    // The posterior-mean start (posterior_start.h) and how strongly the fit is anchored to it:
    // the prior's centre becomes the colour's posterior mean, with these weights (dE^2 per
    // span^2; per unit (ln o)^2 for occlusion) in place of prior.weight / occlusion_weight.
    PosteriorOptions posterior;
    std::array<double, kParamCount> anchor_weight = {0.3, 0.3, 0.3, 0.3, 0.3};
    double anchor_occlusion_weight = 0.1;
    // The prior's source (above). With `table`, InverseMap replaces prior's typical box and
    // centre, occlusion_center and the posterior's occlusion_min and unoccluded_fraction by the
    // table's skin prior when it has one (resolve_prior).
    PriorSource prior_source = PriorSource::table;
    // >= 0: the probability of o = 1 exactly, replacing the chosen prior's (--unoccluded-prior).
    double unoccluded_override = -1;
};

// The options with the prior made explicit: the table's skin prior applied when
// options.prior_source is `table` and the table's model has one, then unoccluded_override.
// The result has prior_source typical and no override (nothing left to apply), so two option
// sets that give the same prior get the same identity. What InverseMap does on construction.
// Throws std::runtime_error for a table whose stored model text has a malformed [skin_prior].
InverseOptions resolve_prior(const SkinTable& table, InverseOptions options);
// "the table's skin prior (SOURCE)" or "MODEL.md's typical box": for notes and `info`.
std::string describe_prior(const SkinTable& table, PriorSource source);

struct InverseResult {
    SkinParams params;
    double occlusion = 1;
    double residual_de00 = kInvalidResidual;
    bool in_gamut = false;
    std::array<double, kParamCount> uncertainty{};  // natural units, per parameter
    double occlusion_uncertainty = 0;
};

// The finish every method shares: the residual (kInvalidResidual when not finite) and the
// in-gamut rule, valid input (finite, every channel > 0) and residual < in_gamut_de00.
inline void set_residual(InverseResult& r, double residual_de00, bool valid_input, double in_gamut_de00) {
    r.residual_de00 = std::isfinite(residual_de00) ? residual_de00 : kInvalidResidual;
    r.in_gamut = valid_input && r.residual_de00 < in_gamut_de00;
}

// FNV-1a 64 over kInverseAlgorithmVersion and every option that changes a result.
uint64_t inverse_identity(const InverseOptions& options);

class InverseMap {
public:
    InverseMap(std::shared_ptr<const ForwardMap> forward, InverseOptions options = {});

    // inverse_identity() of the options it was built with: what an RGB cache records so that a
    // cache solved by another inverse is rebuilt, not reused.
    uint64_t identity() const { return m_identity; }

    const ForwardMap& forward() const { return *m_forward; }
    const std::shared_ptr<const ForwardMap>& forward_ptr() const { return m_forward; }
    const InverseOptions& options() const { return m_options; }
    // The kNN index and the posterior lattice are built on first use (thread-safe), so that a
    // caller that only reads an RGB cache's trusted cells (one colour through the CLI) pays for
    // neither (~0.4 s and ~60 MB for lut/default.h5). warm_up() builds both now: batch callers
    // call it before their parallel loops, so that the builds run on every thread (a first use
    // inside a parallel region builds on one thread while the others wait).
    void warm_up() const;
    const KnnIndex& index() const;
    // Index point i -> (node, occlusion level index).
    size_t node_of(size_t point) const { return point / m_options.occlusion_levels.size(); }
    double occlusion_of(size_t point) const {
        return m_options.occlusion_levels[point % m_options.occlusion_levels.size()];
    }
    // The feature of a linear sRGB colour in knn_space.
    Eigen::Vector3f feature(const Eigen::Vector3d& rgb_linear) const;

    InverseResult invert(const Eigen::Vector3d& rgb_linear) const;
    // The fit's cost for a colour: options().prior, anchored at the colour's posterior mean
    // (centre = that mean, weights anchor_weight / anchor_occlusion_weight, not staged) where it
    // has one. Every fit of the colour (invert, invert_from, the RGB cache's continuation) uses
    // it, so their costs compare.
    FitPrior prior_for(const Eigen::Vector3d& rgb_linear) const;
    // Fit only (no kNN): from a start x0 (warped coordinates, ln o), under prior_for(rgb).
    InverseResult invert_from(const Eigen::Vector3d& rgb_linear, const FitVector& x0) const;
    // Fit only: the exact solution nearest x0 (refine.h nearest_fit, Tikhonov weight
    // near_weight around x0 in place of the prior; the box from options().prior); the RGB
    // cache's refit of its lookup (from rgb_cache.h family_start).
    InverseResult invert_near(const Eigen::Vector3d& rgb_linear, const FitVector& x0, double near_weight) const;
    // rgb: n x 3 linear sRGB, row-major.
    void invert_batch(const float* rgb, size_t n, InverseResult* out) const;

private:
    InverseResult finish(const Eigen::Vector3d& rgb, const Eigen::Vector3d& lab_target,
                         const FitResult& fit, bool valid) const;
    // The fit's prior for a colour: anchored at its posterior mean (x0 = that mean, staged off)
    // where it has one (anchored = true), else options().prior (x0 untouched).
    // sd (when given): the posterior's spread.
    FitPrior fit_prior(const Eigen::Vector3d& rgb, FitVector& x0, FitVector* sd, bool& anchored) const;
    FitVector grid_start(const Eigen::Vector3d& rgb, const Eigen::Vector3d& lab_target) const;
    FitVector select_start(const Eigen::Vector3d& rgb, const Eigen::Vector3d& lab_target, const size_t* idx,
                           size_t k, const FitPrior& prior) const;
    void add_uncertainty(const Eigen::Vector3d& xyz_target, const Eigen::Vector3d& lab_target,
                         const size_t* idx, size_t k, InverseResult& r) const;

    std::shared_ptr<const ForwardMap> m_forward;
    InverseOptions m_options;
    uint64_t m_identity = 0;
    const PosteriorStart* posterior() const;  // null when options.posterior.enabled is off
    mutable std::once_flag m_index_once, m_posterior_once;
    mutable std::unique_ptr<KnnIndex> m_index;
    mutable std::unique_ptr<PosteriorStart> m_posterior;
    // Of table node `node`, computed on demand (a fit's start and the kNN spread read k nodes):
    // its warped coordinates, its natural parameter values, and the mean ln of its linear sRGB
    // channels (rounded to float, as it was stored before).
    WarpedParams node_u(size_t node) const;
    std::array<double, kParamCount> node_value(size_t node) const;
    double node_ln_mean(size_t node) const;
    // Start grid of the staged fit (kStartGrid^2 melanin x blood points, rest at the prior).
    static constexpr int kStartGrid = 64;
    std::unique_ptr<KnnIndex> m_start_index;  // chromaticity of each point
    std::vector<FitVector> m_start_x;
    std::vector<Eigen::Vector3d> m_start_xyz;
    std::vector<double> m_start_ln_mean;
};

}  // namespace skinspace
