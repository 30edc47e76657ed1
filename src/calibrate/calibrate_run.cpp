#include "calibrate/calibrate_run.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "calibrate/skin_prior_fit.h"
#include "config/model_config.h"
#include "core/paths.h"
#include "report/spectral_metrics.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;

std::string fmt(const char* f, double v) {
    char b[64];
    std::snprintf(b, sizeof b, f, v);
    return b;
}

SetFigures summarise(const std::string& label, const std::vector<CalibrationFigures>& f) {
    std::vector<double> rms, nir, red, de;
    for (const CalibrationFigures& x : f) {
        rms.push_back(x.rms_400_700);
        nir.push_back(x.nir_850_950);
        red.push_back(x.nir_750_850);
        de.push_back(x.de00_a);
    }
    return {label, f.size(), quantile(rms, 0.5), quantile(nir, 0.5), quantile(red, 0.5), quantile(de, 0.5)};
}

std::string row(const char* model, const SetFigures& s) {
    char b[256];
    std::snprintf(b, sizeof b, "%-34s %-12s %4zu %9.4f %9.3f %9.3f %8.3f\n", s.label.c_str(), model, s.count,
                  s.rms_400_700, s.nir_750_850, s.nir_850_950, s.de00_a);
    return b;
}

// The base TOML with the constants replaced and table paths made relative to the output.
std::string rewrite_toml(const ModelConfig& base, const Constants& k, const Constants& sd,
                         const std::array<bool, kConstantCount>& free, const std::string& fit_on,
                         const std::string& output, const std::string& header) {
    const ModelConfig c = with_constants(base, k);
    const fs::path base_dir = fs::absolute(fs::path(base.source_path)).parent_path();
    const fs::path out_dir = fs::absolute(fs::path(output.empty() ? base.source_path : output)).parent_path();
    struct Key {
        const char *section, *key;
        double value;
        int constant;  // which fitted constant sets it (-1: none)
    };
    const Key keys[] = {{"baseline", "coefficient", c.baseline.coefficient_per_cm, kBaseline700},
                        {"baseline", "exponent", c.baseline.exponent, kBaselineExponent},
                        {"water", "volume_fraction", c.water_volume_fraction, kWaterFraction},
                        {"scattering", "reduced_at_reference", c.mu_s_reduced_ref_per_cm, kScatteringA500},
                        {"scattering", "mie_exponent", c.mie_exponent, kMieExponent},
                        {"eumelanin", "coefficient", c.eumelanin.coefficient_per_cm, kEumelaninExponent},
                        {"eumelanin", "exponent", c.eumelanin.exponent, kEumelaninExponent}};
    std::istringstream in(base.source_text);
    std::ostringstream out;
    out << header;
    std::string line, section;
    while (std::getline(in, line)) {
        if (!line.empty() && line[0] == '[') section = line.substr(1, line.find(']') - 1);
        if (section == "skin_prior") continue;  // the base's prior: replaced by this fit's (appended)
        const std::string trimmed = line.substr(0, line.find(" ="));
        bool done = false;
        for (const Key& key : keys) {
            if (section != key.section || trimmed != key.key || !free[size_t(key.constant)]) continue;
            const size_t u = line.find("unit = \"");
            const std::string unit = u == std::string::npos ? "1" : line.substr(u + 8, line.find('"', u + 8) - u - 8);
            const ConstantSpec& spec = kConstantSpecs[size_t(key.constant)];
            std::string source = "skinspace calibrate on " + fit_on + ": " + spec.name + " = " +
                                 fmt("%.5g", k[size_t(key.constant)]) + " +- " + fmt("%.2g", sd[size_t(key.constant)]) +
                                 " (bootstrap sd), bounds [" + fmt("%g", spec.min) + ", " + fmt("%g", spec.max) +
                                 "]: " + spec.bound_source;
            for (char& ch : source)
                if (ch == '"') ch = '\'';
            out << key.key << " = { value = " << fmt("%.9g", key.value) << ", unit = \"" << unit << "\", source = \""
                << source << "\" }\n";
            done = true;
        }
        if (!done && trimmed == "table") {
            const size_t q = line.find('"');
            const std::string rel = line.substr(q + 1, line.rfind('"') - q - 1);
            out << "table = \"" << fs::relative(fs::weakly_canonical(base_dir / rel), out_dir).generic_string()
                << "\"\n";
            done = true;
        }
        if (!done) out << line << "\n";
    }
    return out.str();
}

std::string skin_prior_rule(const std::string& fit_on) {
    return "skinspace calibrate on " + fit_on +
           ": per axis the 5th-95th percentile of the per-spectrum fits, centre their median; melanin: MODEL.md's "
           "typical range (the tone axis; the set's tones are not the population's); o ~ U[p5 of the fits, 1]";
}

}  // namespace

std::vector<double> default_fit_wavelengths() {
    std::vector<double> w;
    for (int l = 400; l <= 780; l += 10) w.push_back(l);
    for (int l = 800; l <= 1000; l += 20) w.push_back(l);
    return w;
}

CalibrationOutcome run_calibration(const CalibrateOptions& o) {
    if (o.spectra.empty()) throw std::invalid_argument("calibrate needs measured spectra: --spectra A.csv [B.csv ...]");
    if (o.folds < 2) throw std::invalid_argument("--folds " + std::to_string(o.folds) + " is invalid; use 2 or more");
    auto note = [&](const std::string& s) {
        if (o.progress) std::fprintf(stderr, "calibrate: %s\n", s.c_str());
    };
    const ModelConfig base = load_model_config(o.config.empty() ? default_model_config() : o.config);
    const std::vector<double> wl = o.wavelengths_nm.empty() ? default_fit_wavelengths() : o.wavelengths_nm;
    // Read everything first: a bad file fails before the walks are traced.
    std::vector<FitSpectra> fit_sets, held_sets;
    std::string fit_on;
    for (const std::string& p : o.spectra) {
        fit_sets.push_back(prepare_spectra(read_spectra_csv(p), wl, o.min_bands));
        fit_on += (fit_on.empty() ? "" : ", ") + fs::path(p).stem().string();
    }
    for (const std::string& p : o.report_on) held_sets.push_back(prepare_spectra(read_spectra_csv(p), wl, o.min_bands));
    const FitSpectra data = concat(fit_sets);
    fit_on += " (" + std::to_string(data.size()) + " spectra)";
    if (data.size() < size_t(o.folds))
        throw std::invalid_argument("calibrate: " + std::to_string(data.size()) + " spectra is fewer than --folds " +
                                    std::to_string(o.folds) + "; give more spectra or fewer folds");
    note("tracing white walks at " + std::to_string(wl.size()) + " wavelengths, " + std::to_string(o.lut.walks) +
         " each");
    const CalibrationModel model(base, wl, o.lut);

    CalibrationOutcome r;
    r.base = constants_of(base);
    note("joint fit on " + fit_on);
    CalibrationFitOptions fo_all;
    fo_all.free = o.free;
    const CalibrationFit full = fit_joint(model, data, r.base, fo_all);
    r.fitted = full.constants;
    note("bootstrap, " + std::to_string(o.bootstrap) + " resamples");
    const Bootstrap boot = bootstrap_constants(model, data, full, o.bootstrap, o.seed, fo_all);
    r.sd = boot.sd;
    const std::vector<SpectrumParams> base_params = fit_spectra(model, data, r.base);
    r.fit_base = summarise("fit set (in-sample)", fit_figures(model, data, r.base, base_params));
    r.fit_calibrated = summarise("fit set (in-sample)", fit_figures(model, data, r.fitted, full.params));
    if (o.effects) {
        note("effect of each constant");
        for (int j = 0; j < kConstantCount; ++j) {
            if (!o.free[size_t(j)]) continue;
            CalibrationFitOptions fo = fo_all;
            fo.free[size_t(j)] = false;
            Constants start = r.fitted;
            start[size_t(j)] = r.base[size_t(j)];
            const CalibrationFit f = fit_joint(model, data, start, fo, &full.params);
            const SetFigures s = summarise("", fit_figures(model, data, f.constants, f.params));
            r.effect_rms[size_t(j)] = s.rms_400_700 - r.fit_calibrated.rms_400_700;
            r.effect_nir[size_t(j)] = s.nir_850_950 - r.fit_calibrated.nir_850_950;
        }
    }
    note("cross-validation, " + std::to_string(o.folds) + " folds");
    std::vector<CalibrationFigures> pooled_base, pooled_cal;
    for (int f = 0; f < o.folds; ++f) {
        std::vector<size_t> train, test;
        for (size_t s = 0; s < data.size(); ++s) (int(s % size_t(o.folds)) == f ? test : train).push_back(s);
        const FitSpectra tr = subset(data, train), te = subset(data, test);
        const CalibrationFit fold_fit = fit_joint(model, tr, r.base, fo_all);
        const Constants k = fold_fit.constants;
        if (o.fold_models) {
            // The fold's model: its constants and the skin prior of its training spectra only, so
            // an end-to-end figure on the fold's test spectra (bake, RGB -> invert) is held out.
            const std::string on = fit_on + ", fold " + std::to_string(f) + " of " + std::to_string(o.folds) +
                                   " left out (spectra i with i mod " + std::to_string(o.folds) + " = " +
                                   std::to_string(f) + ")";
            const SkinPrior prior = skin_prior_from_fits(fold_fit.params, base, skin_prior_rule(on));
            r.fold_tomls.push_back(rewrite_toml(base, k, Constants{}, o.free, on, o.fold_output, "") + "\n" +
                                   skin_prior_toml(prior));
        }
        const std::vector<CalibrationFigures> fb = fit_figures(model, te, r.base, fit_spectra(model, te, r.base));
        const std::vector<CalibrationFigures> fc = fit_figures(model, te, k, fit_spectra(model, te, k));
        pooled_base.insert(pooled_base.end(), fb.begin(), fb.end());
        pooled_cal.insert(pooled_cal.end(), fc.begin(), fc.end());
        r.cv_base.push_back(summarise("fold " + std::to_string(f), fb));
        r.cv_calibrated.push_back(summarise("fold " + std::to_string(f), fc));
    }
    r.cv_base.push_back(summarise("cross-validated (pooled folds)", pooled_base));
    r.cv_calibrated.push_back(summarise("cross-validated (pooled folds)", pooled_cal));
    for (size_t h = 0; h < held_sets.size(); ++h) {
        const std::string label = fs::path(o.report_on[h]).stem().string() + " (held out)";
        note("held-out set " + label);
        r.held_base.push_back(
            summarise(label, fit_figures(model, held_sets[h], r.base, fit_spectra(model, held_sets[h], r.base))));
        r.held_calibrated.push_back(
            summarise(label, fit_figures(model, held_sets[h], r.fitted, fit_spectra(model, held_sets[h], r.fitted))));
    }

    std::ostringstream t;
    t << "constants fitted on " << fit_on << ", " << wl.size() << " fit wavelengths " << wl.front() << "-" << wl.back()
      << " nm, " << o.lut.walks << " white walks each\n";
    t << "constant                          base        fitted      bootstrap sd  bounds            "
         "reset-to-base: dRMS400-700  dNIR850-950\n";
    for (int j = 0; j < kConstantCount; ++j) {
        const ConstantSpec& s = kConstantSpecs[size_t(j)];
        char b[320];
        const double v = r.fitted[size_t(j)], span = s.max - s.min;
        const char* flag = !o.free[size_t(j)] ? "  (fixed)"
                           : (v - s.min < 1e-3 * span || s.max - v < 1e-3 * span) ? "  (AT BOUND: sd meaningless)" : "";
        std::snprintf(b, sizeof b, "%-32s %10.5g  %10.5g  %10.2g    [%g, %g]%*s %+10.4f  %+10.3f%s\n", s.name,
                      r.base[size_t(j)], v, o.free[size_t(j)] ? r.sd[size_t(j)] : 0.0, s.min, s.max, 6, "",
                      o.effects && o.free[size_t(j)] ? r.effect_rms[size_t(j)] : NAN,
                      o.effects && o.free[size_t(j)] ? r.effect_nir[size_t(j)] : NAN, flag);
        t << b;
    }
    t << "\nspectral fit per spectrum (medians; at the fit wavelengths; not RGB -> invert)\n";
    t << "set                                model        n   rms400-700  r750-850  r850-950  dE00(A)\n";
    t << row("base", r.fit_base) << row("calibrated", r.fit_calibrated);
    t << row("base", r.cv_base.back()) << row("calibrated", r.cv_calibrated.back());
    for (size_t h = 0; h < r.held_base.size(); ++h) t << row("base", r.held_base[h]) << row("calibrated", r.held_calibrated[h]);
    // Where real skin lands in each model: the fitted per-spectrum parameters (what an RGB
    // inverse's prior over the parameters should cover for that model).
    const char* pnames[kSpectrumParams] = {"melanin", "eumelanin_ratio", "blood", "oxygenation", "thickness_um",
                                           "occlusion"};
    t << "\nfitted per-spectrum parameters on the fit set, median [p5, p95]\n";
    for (const auto& [label, params] : {std::pair<const char*, const std::vector<SpectrumParams>*>{"base", &base_params},
                                        {"calibrated", &full.params}}) {
        t << label << ":";
        for (int q = 0; q < kSpectrumParams; ++q) {
            std::vector<double> v;
            for (const SpectrumParams& p : *params) v.push_back(p[size_t(q)]);
            char b[128];
            std::snprintf(b, sizeof b, " %s %.3g [%.3g, %.3g]", pnames[q], quantile(v, 0.5), quantile(v, 0.05),
                          quantile(v, 0.95));
            t << b << (q + 1 < kSpectrumParams ? ";" : "\n");
        }
    }
    r.summary = t.str();
    std::string header = "# Calibrated by `skinspace calibrate` (src/calibrate; config/CALIBRATION.md).\n";
    std::istringstream lines(r.summary);
    for (std::string l; std::getline(lines, l);) header += "#   " + l + "\n";
    header += "#\n";
    r.prior = skin_prior_from_fits(full.params, base, skin_prior_rule(fit_on));
    r.toml = rewrite_toml(base, r.fitted, r.sd, o.free, fit_on, o.output, header) + "\n" + skin_prior_toml(r.prior);
    return r;
}

}  // namespace skinspace
