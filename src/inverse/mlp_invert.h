#pragma once
// The MLP inverse (method mlp) as InverseResult, for callers that hold the weights themselves
// (benches, the accuracy tests); everyone else goes through make_inverter (inverter.h).
#include "inverse/inverse_map.h"
#include "mlp/skin_mlp.h"

namespace skinspace {

// Encoder parameters and occlusion, residual_de00 = CIEDE2000 between o * colour(params)
// through the table's forward map and the input, in_gamut = valid input and residual <
// in_gamut_de00. Uncertainties 0 (the network gives none). Non-finite input: the weights'
// prior centre, o = 1, residual kInvalidResidual. OpenMP.
void mlp_invert(const SkinMlp& mlp, const ForwardMap& forward, const float* rgb, size_t n, InverseResult* out,
                double in_gamut_de00 = 1.0);

// The encoder's output (u, ln o) as the start of the table inverse's fit (InverseMap::
// invert_from: the staged Levenberg-Marquardt with the prior, no kNN): the table inverse's
// closure from a start that varies smoothly with the colour. Uncertainties 0. Non-finite input
// as above. OpenMP over colours. (`skinspace invert --method mlp --refine always`.)
void mlp_invert_refined(const SkinMlp& mlp, const InverseMap& inverse, const float* rgb, size_t n, InverseResult* out);

}  // namespace skinspace
