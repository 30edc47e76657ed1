#pragma once
// The skin prior from calibrate's per-spectrum fits (config/skin_prior.h): where the measured
// spectra of the fit set lie in the calibrated model, for the inverse to choose within each
// colour's family of exact solutions.
//
// The rule (stated, not tuned): per axis the box is the 5th-95th percentile of the fitted
// values and the centre their median; melanin keeps MODEL.md's typical range (it is the tone
// axis the colour itself fixes, and a fit set's tones are not the population's). Occlusion:
// o ~ U[p5 of fitted o, 1], centre the median, and P(o = 1) the share of fits at o >= 0.995.
// A box narrower than 2 % of the model's range on an axis (every fit on one bound) is widened
// to that, so the prior stays a box. Pure function; thread-safe.
#include <string>
#include <vector>

#include "calibrate/calibration_model.h"
#include "config/skin_prior.h"

namespace skinspace {

// params: the per-spectrum fits (natural units, thickness in um, then occlusion); ranges: the
// model's parameter ranges (the box is clamped into them). Throws std::invalid_argument when
// params is empty.
SkinPrior skin_prior_from_fits(const std::vector<SpectrumParams>& params, const ModelConfig& ranges,
                               const std::string& source);

}  // namespace skinspace
