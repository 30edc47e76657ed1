#pragma once
// InverseMap: linear sRGB albedo (Rec.709 primaries, D65; the working space) -> the five skin
// parameters and an occlusion o in (0, 1] with rgb = o * albedo(params).
//
// Pipeline per colour:
//   1. kNN (KnnIndex, exact) over the table's node colours, each node entered at several
//      occlusion levels (o * albedo for o in occlusion_levels), in the feature space
//      `knn_space` (log linear sRGB by default: occlusion is then a pure shift along (1,1,1)
//      and distances are relative, like the eye's; the comparison with linear RGB and CIELAB
//      is in the closing note of issue 4, measured with inverse_closure_tool);
//   2. start = inverse-distance-weighted mean of the k neighbours' (u, ln o), u the warped
//      coordinates of grid.h;
//   3. bounded Levenberg-Marquardt through the ForwardMap (refine.h: the perceptual error and
//      the prior that splits melanin from occlusion, with its weights in InverseOptions::prior).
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
// threads (see KnnIndex). invert_batch() runs OpenMP over the colours.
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

enum class KnnSpace { linear_rgb, log_rgb, lab };
KnnSpace parse_knn_space(const std::string& name);  // "linear_rgb" | "log_rgb" | "lab"
const char* knn_space_name(KnnSpace s);

constexpr double kInvalidResidual = 1000.0;  // residual reported for a non-finite input

struct InverseOptions {
    KnnSpace knn_space = KnnSpace::log_rgb;
    int k = 8;
    std::vector<double> occlusion_levels = {1.0, 0.8, 0.64, 0.5, 0.4, 0.3};
    FitPrior prior;
    int max_iterations = 30;
    double in_gamut_de00 = 1.0;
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
    void add_uncertainty(const Eigen::Vector3d& xyz_target, const Eigen::Vector3d& lab_target,
                         const size_t* idx, size_t k, InverseResult& r) const;

    std::shared_ptr<const ForwardMap> m_forward;
    InverseOptions m_options;
    std::unique_ptr<KnnIndex> m_index;
    std::vector<WarpedParams> m_node_u;  // warped coordinates per node
};

}  // namespace skinspace
