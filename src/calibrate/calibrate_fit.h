#pragma once
// Fitting the model's global constants to measured spectra (issue 14), each spectrum keeping its
// own five parameters and occlusion (calibration_model.h).
//
// Data: each measured spectrum is read at the fit wavelengths (linear interpolation between its
// two neighbouring samples, used only where both were measured; "usable bands"). A spectrum with
// fewer than min_bands usable bands is refused (prepare_spectra throws, naming it, its count,
// the minimum and the fit range).
// Objective: sum over spectra and usable bands of (R_model - R_measured)^2, unweighted.
// Solver: Levenberg-Marquardt over all unknowns at once (free constants + 6 per spectrum), in
// bounded coordinates x = lo + (hi - lo) sigmoid(z) (log-scaled for melanin and blood), so every
// constant and parameter stays strictly inside its bounds; forward-difference Jacobian (the
// per-spectrum columns only touch their own spectrum's residuals). Per-spectrum starts: the best
// of a 3 x 2 melanin x blood grid after a per-spectrum fit at the starting constants.
// Uncertainty: bootstrap over spectra (resampled with replacement, fixed seed, warm start from
// the full fit): the standard deviation of each constant over the resamples.
// Cross-validation: fold f holds spectra with index % folds == f; constants fitted on the other
// folds (from the starting constants), held-out spectra then fitted with those constants fixed.
// Deterministic: single-threaded, fixed seeds: same inputs give bitwise the same result.
// Thread-safety: free functions over const inputs.
#include <array>
#include <string>
#include <vector>

#include "calibrate/calibration_model.h"
#include "color/spectra_csv.h"

namespace skinspace {

struct FitSpectra {
    std::vector<std::string> names;
    std::vector<std::vector<double>> values;  // per spectrum, per fit wavelength; NaN = unusable
    size_t size() const { return names.size(); }
};

// Throws std::invalid_argument "PATH: spectrum 'NAME' has N usable bands at the fit wavelengths
// A-B nm (need at least M); ..." for a spectrum with too few.
FitSpectra prepare_spectra(const MeasuredSpectra& m, const std::vector<double>& fit_wavelengths_nm, size_t min_bands);
FitSpectra concat(const std::vector<FitSpectra>& sets);
FitSpectra subset(const FitSpectra& s, const std::vector<size_t>& index);

struct CalibrationFitOptions {
    std::array<bool, kConstantCount> free{true, true, true, true, true, true};
    int max_iterations = 400;
    double relative_tolerance = 1e-9;  // stop when the cost falls by less than this share
};

struct CalibrationFit {
    Constants constants{};
    std::vector<SpectrumParams> params;  // one per spectrum
    double cost = 0;                     // sum of squared residuals
    int iterations = 0;
};

// Joint fit of the free constants and every spectrum's parameters, starting from `start`
// (and from `warm` per-spectrum parameters when given, else from the start grid).
CalibrationFit fit_joint(const CalibrationModel& model, const FitSpectra& data, const Constants& start,
                    const CalibrationFitOptions& options = {}, const std::vector<SpectrumParams>* warm = nullptr);
// Per-spectrum parameters with the constants fixed.
std::vector<SpectrumParams> fit_spectra(const CalibrationModel& model, const FitSpectra& data, const Constants& k);

// Figures of one spectrum's fit, on the fit wavelengths (usable bands only).
struct CalibrationFigures {
    double rms_400_700 = 0;  // RMS over usable fit wavelengths in 400-700 nm
    double nir_850_950 = 0;  // median of model / measured over usable fit wavelengths in 850-950
    double nir_750_850 = 0;
    double de00_a = 0;       // CIEDE2000 under illuminant A (2-degree), both sides on the usable bands
};
std::vector<CalibrationFigures> fit_figures(const CalibrationModel& model, const FitSpectra& data, const Constants& k,
                                    const std::vector<SpectrumParams>& p);

struct Bootstrap {
    Constants sd{};
    std::vector<Constants> samples;
};
Bootstrap bootstrap_constants(const CalibrationModel& model, const FitSpectra& data, const CalibrationFit& full,
                              int resamples, uint64_t seed, const CalibrationFitOptions& options = {});

}  // namespace skinspace
