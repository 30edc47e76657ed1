#pragma once
// PosteriorStart: the posterior mean of the six fit unknowns (warped parameters u, ln o) given
// a linear sRGB colour, under the typical-skin prior, tabulated on a lattice over the colour's
// chromaticity and log brightness. It is the start and the anchor of the inverse fit
// (inverse_map.h).
//
// Why. rgb = o * albedo(p) gives three numbers for six unknowns; every colour is matched by a
// 3-D family of (p, o). A single "least cost" member picked by a fixed prior centre is biased
// (o pulled to the centre) and jumps between separate families from one colour to the next
// (light skin under occlusion vs darker skin at o = 1). The posterior mean averages the whole
// family, weighted by how likely each member is under the prior, so it is the least-squares
// optimal estimate and a smooth function of the colour.
//
// The prior: u uniform over the typical-skin box of FitPrior (MODEL.md ranges, in the warped
// axes of the table) and o uniform in [occlusion_min, 1], independent. Conditioning on the
// colour: with q = ln rgb, chromaticity c = (q_r - q_g, q_g - q_b) is blind to o and the mean
// m = mean(q) = ln o + mean(ln albedo). So each prior draw p_i with chromaticity c_i and mean
// m_i explains a colour (c, m) when c = c_i, with o_i = exp(m - m_i); its weight is the prior
// density of o at o_i times the Jacobian do / d ln o = o_i (zero outside [occlusion_min, 1]).
//
// The lattice: `samples` draws (fixed seed, so the lattice is a pure function of the table and
// the options), each splatted bilinearly into the chromaticity cells of every brightness level
// m_j its o-window reaches, accumulating the weight W and the weighted sums of u and ln o and of
// their squares (for the spread).
// Each level is then blurred by a Gaussian of blur_cells cells (kernel regression: it removes
// the sampling noise of the draws and makes the estimate smooth). A lookup interpolates W and
// the sums trilinearly and divides. Where W is below min_weight (the colour has no typical-skin
// explanation at any o in the window: lips, veins, out-of-gamut input) the lookup reports no
// estimate and the caller starts elsewhere.
//
// Measured on lut/default.h5 (tools/bench/occlusion_floor_tool, typical tones at o ~ U[0.3, 1]):
// the inverse anchored on this estimate has median |o error| 0.069, the exact posterior median
// 0.068 and the Bayes floor of any RGB-only estimator 0.058 (issue 4 note).
// Build: ~0.3 s on 2 cores (the draws' colours, the splats, the blur); the lattice is
// chroma_cells^2 x brightness_cells x 13 floats (54 MB at the defaults).
// Thread-safety: immutable after construction; estimate() is const and allocation-free.
// Throws (constructor): std::invalid_argument for bad options.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "forward/forward_map.h"
#include "inverse/refine.h"

namespace skinspace {

struct PosteriorOptions {
    bool enabled = true;
    int samples = 1 << 18;        // prior draws
    uint64_t seed = 0x5EED2026;   // of the draws
    double occlusion_min = 0.3;   // o ~ U[occlusion_min, 1] in the prior, with probability 1 - pi
    // pi: prior probability of o = 1 exactly, in [0, 1). 0.5 measured best of 0, 0.3, 0.5, 0.7,
    // 0.9 over both the demo face (mostly unoccluded) and typical tones at o ~ U[0.3, 1].
    double unoccluded_fraction = 0.5;
    int chroma_cells = 128;       // lattice cells per chromaticity axis
    int brightness_cells = 64;    // lattice cells along m
    double blur_cells = 1.5;      // Gaussian sigma of the kernel regression, in cells
    double min_weight = 2.0;      // W below this (in draws' worth of weight): no estimate
};

class PosteriorStart {
public:
    // The typical box is prior.typical_min / typical_max (clamped to the table's ranges).
    PosteriorStart(const ForwardMap& forward, const FitPrior& prior, const PosteriorOptions& options);

    // Posterior mean (u, ln o) of a linear sRGB colour and, with `sd`, its standard deviation
    // (the spread of the family of solutions under the prior); false (x, sd untouched) where the
    // colour has too little prior weight, or a channel is not positive and finite.
    bool estimate(const Eigen::Vector3d& rgb_linear, FitVector& x, FitVector* sd = nullptr,
                  double* weight = nullptr) const;

    const PosteriorOptions& options() const { return m_options; }

private:
    static constexpr int kSums = 1 + 2 * kFitDims;  // W, W-weighted (u, ln o), then their squares
    PosteriorOptions m_options;
    int m_nc = 0, m_nm = 0;
    double m_c0[2] = {}, m_inv_dc[2] = {}, m_m0 = 0, m_inv_dm = 0;
    std::vector<float> m_sums;  // [level][c1][c2][kSums]
};

}  // namespace skinspace
