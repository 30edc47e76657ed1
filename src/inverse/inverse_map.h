#pragma once
// InverseMap: linear sRGB albedo (Rec.709 primaries, D65; the working space) -> the five skin
// parameters and an occlusion o in (0, 1] with rgb = o * albedo(params).
//
// Pipeline per colour:
//   1. start: the colour's chromaticity (ln RGB minus its mean, blind
//      to a grey factor) is looked up among a 64 x 64 melanin x blood grid at the prior's
//      eumelanin ratio, oxygenation and thickness; of its 4 nearest, the one with the least
//      cost (colour after the closed-form grey factor o = exp(mean ln(rgb / rgb_node)), plus
//      the prior) is the start. The same lookup for every colour, so the start is a
//      deterministic function of the chromaticity;
//   2. bounded Levenberg-Marquardt through the ForwardMap (refine.h), first melanin, blood, o,
//      then all six, minimising the perceptual error plus the prior that splits melanin from
//      occlusion (weights, centre and typical-skin wall in InverseOptions::prior);
//   3. fallback, when that leaves more than fallback_de00 (dE00): exact kNN (KnnIndex) over the
//      table's node colours in `knn_space` (chroma by default; linear_rgb, log_rgb and lab
//      enter each node at every occlusion level o * albedo, o in occlusion_levels; the
//      comparison is in the closing note of issue 4, measured with inverse_closure_tool); of
//      the k neighbours the one of least cost (as in 1) starts an unstaged fit, and the lower
//      final cost wins;
// The kNN also feeds the uncertainty below (when on).
// Output: parameters, occlusion, residual CIEDE2000 between the fitted and the input colour,
// in_gamut = (input valid and residual < in_gamut_de00), and per-parameter uncertainty: the
// spread (weighted standard deviation, natural units) of the k neighbours, each with its
// best grey factor o* = clamp(Y_input / Y_node, o_min, 1), weighted by
// exp(-dE00^2 / (2 uncertainty_de00^2)): how much the parameter can change among colours
// within ~1 dE00 of the input. Where melanin and occlusion trade off, both spreads are large.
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
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "forward/forward_map.h"
#include "inverse/knn_index.h"
#include "inverse/refine.h"

namespace skinspace {

enum class KnnSpace { linear_rgb, log_rgb, lab, chroma };
// "linear_rgb" | "log_rgb" | "lab" | "chroma"
KnnSpace parse_knn_space(const std::string& name);
const char* knn_space_name(KnnSpace s);

constexpr double kInvalidResidual = 1000.0;  // residual reported for a non-finite input

struct InverseOptions {
    KnnSpace knn_space = KnnSpace::chroma;
    int k = 8;
    std::vector<double> occlusion_levels = {1.0, 0.8, 0.64, 0.5, 0.4, 0.3};
    FitPrior prior;
    int max_iterations = 8;  // per stage of the fit (closure p99 0.06 at 12, 0.12 at 6; cost ~linear)
    double in_gamut_de00 = 1.0;
    // When the fit from the start grid leaves more than this (dE00), it is redone from the best
    // table node and the lower cost kept.
    double fallback_de00 = 0.3;
    bool uncertainty = true;
    double uncertainty_de00 = 1.0;
};

struct InverseResult {
    SkinParams params;
    double occlusion = 1;
    double residual_de00 = kInvalidResidual;
    bool in_gamut = false;
    std::array<double, kParamCount> uncertainty{};  // natural units, per parameter
    double occlusion_uncertainty = 0;
};

class InverseMap {
public:
    InverseMap(std::shared_ptr<const ForwardMap> forward, InverseOptions options = {});

    const ForwardMap& forward() const { return *m_forward; }
    const InverseOptions& options() const { return m_options; }
    const KnnIndex& index() const { return *m_index; }
    // Index point i -> (node, occlusion level index).
    size_t node_of(size_t point) const { return point / m_options.occlusion_levels.size(); }
    double occlusion_of(size_t point) const {
        return m_options.occlusion_levels[point % m_options.occlusion_levels.size()];
    }
    // The feature of a linear sRGB colour in knn_space.
    Eigen::Vector3f feature(const Eigen::Vector3d& rgb_linear) const;

    InverseResult invert(const Eigen::Vector3d& rgb_linear) const;
    // Fit only (no kNN): from a start x0 (warped coordinates, ln o).
    InverseResult invert_from(const Eigen::Vector3d& rgb_linear, const FitVector& x0) const;
    // rgb: n x 3 linear sRGB, row-major.
    void invert_batch(const float* rgb, size_t n, InverseResult* out) const;

private:
    InverseResult finish(const Eigen::Vector3d& rgb, const Eigen::Vector3d& lab_target,
                         const FitResult& fit, bool valid) const;
    FitVector grid_start(const Eigen::Vector3d& rgb, const Eigen::Vector3d& lab_target) const;
    FitVector select_start(const Eigen::Vector3d& rgb, const Eigen::Vector3d& lab_target, const size_t* idx,
                           size_t k) const;
    void add_uncertainty(const Eigen::Vector3d& xyz_target, const Eigen::Vector3d& lab_target,
                         const size_t* idx, size_t k, InverseResult& r) const;

    std::shared_ptr<const ForwardMap> m_forward;
    InverseOptions m_options;
    std::unique_ptr<KnnIndex> m_index;
    std::vector<WarpedParams> m_node_u;  // warped coordinates per node
    std::vector<float> m_node_ln_mean;   // mean ln linear sRGB channel per node
    std::vector<double> m_node_value;    // natural parameter values per node (N x 5)
    // Start grid of the staged fit (kStartGrid^2 melanin x blood points, rest at the prior).
    static constexpr int kStartGrid = 64;
    std::unique_ptr<KnnIndex> m_start_index;  // chromaticity of each point
    std::vector<FitVector> m_start_x;
    std::vector<Eigen::Vector3d> m_start_xyz;
    std::vector<double> m_start_ln_mean;
};

}  // namespace skinspace
