#pragma once
// `skinspace calibrate`: the whole calibration, from measured spectra to a model TOML.
//
// 1. Fit spectra (--spectra) -> prepare_spectra at the fit wavelengths (refusing short ones).
// 2. Full joint fit of the free constants from the base config (calibrate_fit.h).
// 3. Bootstrap over spectra: the uncertainty of each constant.
// 4. Effect of each constant: refit with that one held at the base config's value (the others
//    free); the change in the fit's median RMS 400-700 nm and NIR 850-950 ratio.
// 5. k-fold cross-validation within the fit spectra (each fold's figures from constants fitted
//    without it), and the figures of held-out sets (--report-on) that never enter any fit, for
//    the base model and the calibrated one side by side. Figures are those of fit_figures():
//    the model's best spectral fit per spectrum at the fit wavelengths (not RGB -> invert).
// 6. The TOML: the base config's text with the five constants replaced, each line's source
//    naming the fit, its bootstrap sd and its bound's source; a comment block with the report.
// Deterministic (calibrate_fit.h): the same inputs give the same TOML bytes (no times in it).
// Thread-safety: one call at a time per process is the intended use (the walks use OpenMP).
#include <array>
#include <string>
#include <vector>

#include "calibrate/calibrate_fit.h"
#include "config/skin_prior.h"

namespace skinspace {

struct CalibrateOptions {
    std::vector<std::string> spectra;    // fit sets
    std::vector<std::string> report_on;  // held-out sets (figures only)
    std::string config;                  // base model (empty = config/model.toml)
    std::string output;                  // where the TOML will be written: its table paths are
                                         // made relative to this file's folder
    std::vector<double> wavelengths_nm;  // empty = default_fit_wavelengths()
    size_t min_bands = 12;
    int folds = 5;
    int bootstrap = 16;
    uint64_t seed = 14;
    LutOptions lut;
    bool effects = true;
    // Which constants are fitted. The reduced-scattering magnitude is fixed by default: diffuse
    // reflectance is invariant under mu_s -> k mu_s, mu_a -> k mu_a, t -> t / k, and melanin,
    // blood and thickness are free per spectrum, so it trades exactly against baseline and
    // water (config/CALIBRATION.md); its spectral shape (Mie exponent) is identifiable.
    // eumelanin_exponent: fixed by default; freed, NIST half A drives it to its -5 bound and every
    // spectrum to eumelanin_ratio 1 (was 0.001) for 0.0002 less RMS (config/CALIBRATION.md).
    std::array<bool, kConstantCount> free{true, true, true, false, true, false};
    bool progress = true;                // one line per stage on stderr
    // Also one model per cross-validation fold: its constants and skin prior fitted without the
    // fold (CalibrationOutcome::fold_tomls), table paths relative to fold_output's folder.
    bool fold_models = false;
    std::string fold_output;
};

// 400-780 nm every 10 nm (colour), 800-1000 nm every 20 nm (NIR).
std::vector<double> default_fit_wavelengths();

struct SetFigures {
    std::string label;
    size_t count = 0;
    double rms_400_700 = 0, nir_850_950 = 0, nir_750_850 = 0, de00_a = 0;  // medians
};

struct CalibrationOutcome {
    Constants base{}, fitted{}, sd{};
    std::array<double, kConstantCount> effect_rms{}, effect_nir{};  // figure with the constant reset, minus fitted
    SetFigures fit_base, fit_calibrated;                             // in-sample, all fit spectra
    std::vector<SetFigures> cv_base, cv_calibrated;                  // per fold; [folds] = pooled
    std::vector<SetFigures> held_base, held_calibrated;              // per --report-on set
    SkinPrior prior;                     // where the fit set lies in the calibrated model
    std::string toml;                    // the calibrated model, its [skin_prior] last
    std::vector<std::string> fold_tomls; // fold_models: fold f's model
    std::string summary;  // the report as text (also in the TOML's comment block)
};

CalibrationOutcome run_calibration(const CalibrateOptions& options);

}  // namespace skinspace
