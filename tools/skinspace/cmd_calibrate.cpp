// `skinspace calibrate`: fit the model's global constants to measured spectra (src/calibrate)
// and write the calibrated model as a TOML next to config/model.toml's format.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "calibrate/calibrate_run.h"
#include "cli_errors.h"
#include "commands.h"
#include "core/atomic_file.h"
#include "core/output_policy.h"

namespace skinspace::cli {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDescription = R"(Fits global constants of the skin model to measured reflectance spectra.

Each spectrum keeps its own five parameters and occlusion free; five constants are fitted
jointly: baseline absorption at 700 nm and its exponent, water fraction, reduced scattering at
500 nm and the Mie exponent (bounds and their sources in the output TOML and
config/CALIBRATION.md). The model is evaluated by reweighting white Monte Carlo walks traced
once per fit wavelength (400-780 nm every 10 nm, 800-1000 nm every 20 nm).
Prints, per constant: base value, fitted value, bootstrap sd, and what resetting it to the base
value does to the fit; then the fit's figures in-sample, k-fold cross-validated within the fit
spectra, and on --report-on sets that never enter the fit (base and calibrated model side by
side; figures of the best spectral fit at the fit wavelengths, not of RGB -> invert).
Deterministic: the same inputs write the same TOML.
Spectra: CSV as for `skinspace report` (first column wavelength_nm). A spectrum with fewer than
--min-bands usable fit wavelengths is refused.)";

struct Options {
    std::vector<std::string> spectra, report_on;
    std::string config, output, fold_models;
    int folds = 5, bootstrap = 16;
    uint64_t walks = 6000;
    size_t min_bands = 12;
    bool quiet = false, no_effects = false;
};

void run(const Options& o) {
    std::vector<std::string> inputs = o.spectra;
    inputs.insert(inputs.end(), o.report_on.begin(), o.report_on.end());
    if (!o.config.empty()) inputs.push_back(o.config);
    if (o.walks < 100 || o.walks > 100'000'000)
        throw UsageError("--walks " + std::to_string(o.walks) + " is outside [100, 1e8]; 6000 per wavelength is the default");
    if (o.folds < 2) throw UsageError("--folds " + std::to_string(o.folds) + " is invalid; use 2 or more");
    if (o.bootstrap < 0 || o.bootstrap > 10000)
        throw UsageError("--bootstrap " + std::to_string(o.bootstrap) + " is outside [0, 10000] (default 16)");
    if (o.min_bands < 1 || o.min_bands > 10000)
        throw UsageError("--min-bands " + std::to_string(o.min_bands) + " is outside [1, 10000] (default 12)");
    refuse_output_over_inputs({o.output}, inputs);
    CalibrateOptions c;
    c.spectra = o.spectra;
    c.report_on = o.report_on;
    c.config = o.config;
    c.output = o.output;
    c.folds = o.folds;
    c.bootstrap = o.bootstrap;
    c.lut.walks = o.walks;
    c.min_bands = o.min_bands;
    c.effects = !o.no_effects;
    c.progress = !o.quiet;
    c.fold_models = !o.fold_models.empty();
    c.fold_output = o.fold_models + "/fold_0.toml";
    if (c.fold_models) {
        std::error_code ec;
        if (!fs::is_directory(o.fold_models, ec))
            throw std::runtime_error("--fold-models " + o.fold_models + ": not a folder; create it first");
    }
    const CalibrationOutcome r = run_calibration(c);
    write_file_atomically(o.output, r.toml);
    for (size_t f = 0; f < r.fold_tomls.size(); ++f)
        write_file_atomically(o.fold_models + "/fold_" + std::to_string(f) + ".toml", r.fold_tomls[f]);
    std::fputs(r.summary.c_str(), stdout);
    if (!o.quiet) std::fprintf(stderr, "calibrate: wrote %s\n", o.output.c_str());
}

}  // namespace

void add_calibrate_command(CLI::App& app) {
    auto o = std::make_shared<Options>();
    CLI::App* sub = app.add_subcommand("calibrate", "fit the model's global constants to measured spectra (TOML)");
    sub->description(kDescription);
    sub->add_option("--spectra", o->spectra, "measured spectra CSV files to fit")->required();
    sub->add_option("--report-on", o->report_on, "held-out spectra CSV files: figures only, never fitted");
    sub->add_option("--config", o->config, "base model TOML (default config/model.toml)");
    sub->add_option("-o,--output", o->output, "calibrated model TOML")->required();
    sub->add_option("--folds", o->folds, "cross-validation folds within the fit spectra (default 5)");
    sub->add_option("--bootstrap", o->bootstrap, "bootstrap resamples for the uncertainty (default 16)");
    sub->add_option("--walks", o->walks, "white walks per fit wavelength (default 6000)");
    sub->add_option("--fold-models", o->fold_models,
                    "also write FOLDER/fold_F.toml: each cross-validation fold's model (constants and skin prior "
                    "fitted without fold F), to bake and check held-out end to end (tools/bench/calibrated_cv.sh)");
    sub->add_option("--min-bands", o->min_bands, "least usable fit wavelengths per spectrum (default 12)");
    sub->add_flag("--no-effects", o->no_effects, "skip the per-constant reset refits");
    sub->add_flag("-q,--quiet", o->quiet, "no progress on stderr");
    sub->callback([o] { run(*o); });
}

}  // namespace skinspace::cli
