// Calibration (src/calibrate): the reweighted-walk model against the shipped table, the
// scattering rescale identity, recovery of known constants from synthetic spectra, determinism
// of the TOML, and the refusal of short spectra. Small walk counts keep it to seconds; the
// tolerances say which noise they cover.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "calibrate/calibrate_run.h"
#include "config/model_config.h"
#include "core/paths.h"
#include "report/similarity_report.h"
#include "support/temp_dir.h"
#include "table/table_io.h"

namespace {

using namespace skinspace;

ModelConfig paper() { return load_model_config(std::string(SKINSPACE_ROOT_DIR) + "/config/model.toml"); }

LutOptions lut(uint64_t walks) {
    LutOptions o;
    o.walks = walks;
    return o;
}

// 4000 walks: R's Monte Carlo error ~1 % relative; the table (5e5 walks) is PCA-reconstructed
// (max error 0.0055 absolute); the lattice interpolates in sqrt(t) and ln mu_a. 3 % relative
// plus 0.004 absolute covers them.
constexpr double kTableRelTol = 0.03, kTableAbsTol = 0.004;

TEST(CalibrationModel, BaseConstantsReproduceTheShippedTableAtItsNodes) {
    const std::string path = std::string(SKINSPACE_ROOT_DIR) + "/lut/default.h5";
    const SkinTable table = read_table(path, TableReadOptions{false});
    const std::vector<double> wl = {450, 560, 650, 800, 900};
    // The model the table was baked from (its stored text; the calibrated one since issue 14).
    const ModelConfig baked = parse_model_config(table.provenance.model_toml, path, std::string(SKINSPACE_ROOT_DIR) + "/config");
    const CalibrationModel model(baked, wl, lut(4000));
    std::vector<float> spec(table.wavelengths());
    for (size_t node : {table.nodes() / 3, table.nodes() / 2 + 1234, table.nodes() / 5 + 77}) {
        const SkinParams p = node_params(table.grid, node);
        table.spectrum(node, spec.data());
        const std::vector<double> r =
            model.spectrum({p.melanin, p.eumelanin_ratio, p.blood, p.oxygenation, p.thickness_um, 1.0},
                           constants_of(baked));
        for (size_t i = 0; i < wl.size(); ++i) {
            const size_t j = size_t(std::lround((wl[i] - 380) / 2));
            ASSERT_EQ(table.wavelengths_nm[j], wl[i]);
            EXPECT_NEAR(r[i], spec[j], kTableAbsTol + kTableRelTol * spec[j]) << "node " << node << " at " << wl[i] << " nm: " << r[i] << " vs " << spec[j] << " params " << p.melanin << " " << p.eumelanin_ratio << " " << p.blood << " " << p.oxygenation << " " << p.thickness_um;
        }
    }
}

TEST(CalibrationModel, ScatteringScaleReadOffTheLatticeMatchesWalksInTheScaledMedium) {
    // Walks in the paper's medium read at k = 1.3 (length rescale) vs walks traced in a medium
    // with 1.3 x the scattering: independent walks, 4000 each: ~1.5 % relative noise between them.
    constexpr double kIndependentRunsRelTol = 0.05;
    const std::vector<double> wl = {500, 700, 900};
    ModelConfig scaled = paper();
    scaled.mu_s_reduced_ref_per_cm *= 1.3;
    const CalibrationModel a(paper(), wl, lut(4000)), b(scaled, wl, lut(4000));
    const SpectrumParams p = {0.002, 0.7, 0.02, 0.75, 80, 1.0};  // little melanin: more scattering = brighter
    Constants k = constants_of(paper());
    k[kScatteringA500] *= 1.3;
    const std::vector<double> ra = a.spectrum(p, k), rb = b.spectrum(p, constants_of(scaled));
    for (size_t i = 0; i < wl.size(); ++i) EXPECT_NEAR(ra[i] / rb[i], 1.0, kIndependentRunsRelTol) << wl[i];
    // And the rescale is not a no-op: the scaled medium is brighter.
    EXPECT_GT(ra[2], a.spectrum(p, constants_of(paper()))[2] * 1.02);  // simulate: 0.727 -> 0.760 at 900 nm
}

std::string write_csv(const skinspace::testing::TempDir& dir, const std::string& name, const std::vector<double>& wl,
                      const std::vector<std::vector<double>>& v) {
    const std::string path = dir.file(name);
    std::ofstream f(path);
    f << "wavelength_nm";
    for (size_t s = 0; s < v.size(); ++s) f << ",s" << s;
    f << "\n";
    f.precision(10);
    for (size_t i = 0; i < wl.size(); ++i) {
        f << wl[i];
        for (const auto& sp : v) f << "," << sp[i];
        f << "\n";
    }
    return path;
}

constexpr uint64_t kRecoveryWalks = 600;
constexpr double kRecoveryNoise = 0.0005;

TEST(Calibrate, RecoversKnownConstantsFromSyntheticSpectraWithinTheirUncertainty) {
    // Synthetic spectra from the same lattice (so the model is exact and only the fit is tested),
    // with kRecoveryNoise reflectance noise, constants well inside their bounds.
    // Why 0.0005 and not more: every spectrum brings six nuisance parameters of its own, and a
    // joint least-squares fit of shared constants with per-spectrum nuisances carries a bias of
    // order noise^2 (the Neyman-Scott problem) that a bootstrap over spectra does not see. At
    // 0.002 it was measured at ~2 bootstrap sd (Mie exponent -0.58 for -0.80) while the
    // noise-free fit recovers every constant: the bootstrap sd is a floor of the uncertainty on
    // noisy data, not its whole (config/CALIBRATION.md).
    const std::vector<double> wl = default_fit_wavelengths();
    const CalibrationModel model(paper(), wl, lut(kRecoveryWalks));
    // Scattering magnitude at the paper's value: it is not identifiable (calibrate_run.h) and
    // stays fixed.
    const Constants truth = {0.6, -2.0, 0.6, 36.4, -0.8, -3.8};
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0, 1);
    std::normal_distribution<double> noise(0, kRecoveryNoise);
    FitSpectra data;
    for (int s = 0; s < 20; ++s) {
        const SpectrumParams p = {0.005 + 0.2 * u(rng), 0.5 + 0.4 * u(rng), 0.005 + 0.05 * u(rng),
                                  0.6 + 0.3 * u(rng),   40 + 160 * u(rng), 0.85 + 0.15 * u(rng)};
        std::vector<double> r = model.spectrum(p, truth);
        for (double& v : r) v += noise(rng);
        data.names.push_back("s" + std::to_string(s));
        data.values.push_back(r);
    }
    CalibrationFitOptions fo;
    fo.free = {true, true, true, false, true, true};  // every identifiable constant, eumelanin's too
    const CalibrationFit fit = fit_joint(model, data, constants_of(paper()), fo);
    const Bootstrap boot = bootstrap_constants(model, data, fit, 8, 3, fo);
    EXPECT_EQ(fit.constants[kScatteringA500], 36.4);
    {
        CalibrationFitOptions fixed;
        fixed.free.fill(false);
        const CalibrationFit at_truth = fit_joint(model, data, truth, fixed);
        // The fit reaches the noise floor, not a local minimum above it (a 60-iteration,
        // one-round fit stopped 2 % above it).
        EXPECT_LT(fit.cost, at_truth.cost * 1.03) << fit.iterations << " iterations";
    }
    for (int j = 0; j < kConstantCount; ++j) {
        if (!fo.free[size_t(j)]) continue;
        const ConstantSpec& spec = kConstantSpecs[size_t(j)];
        EXPECT_GT(fit.constants[size_t(j)], spec.min) << spec.name;
        EXPECT_LT(fit.constants[size_t(j)], spec.max) << spec.name;
        // 3 bootstrap sd, plus 1 % of the bound range for a resample count of 8 that can
        // underestimate the sd.
        const double tol = 3 * boot.sd[size_t(j)] + 0.01 * (spec.max - spec.min);
        EXPECT_NEAR(fit.constants[size_t(j)], truth[size_t(j)], tol) << spec.name << " sd " << boot.sd[size_t(j)];
    }
}

TEST(Calibrate, SameInputsWriteTheSameTomlWhichLoadsWithConstantsInsideBounds) {
    skinspace::testing::TempDir dir;
    std::vector<double> wl;  // a coarser grid than the default keeps the two runs to seconds
    for (double l = 400; l <= 1000; l += 30) wl.push_back(l);
    const CalibrationModel model(paper(), wl, lut(300));
    std::vector<std::vector<double>> spectra;
    for (int s = 0; s < 6; ++s)
        spectra.push_back(model.spectrum({0.01 + 0.03 * s, 0.7, 0.01 + 0.004 * s, 0.75, 60.0 + 20 * s, 1.0},
                                         {0.5, -2.5, 0.65, 36.4, -0.5, -3.33}));
    CalibrateOptions o;
    o.spectra = {write_csv(dir, "synthetic.csv", wl, spectra)};
    o.output = dir.file("fitted.toml");
    o.wavelengths_nm = wl;
    o.lut.walks = 300;
    o.folds = 2;
    o.bootstrap = 2;
    o.effects = false;
    o.progress = false;
    const CalibrationOutcome a = run_calibration(o), b = run_calibration(o);
    EXPECT_EQ(a.toml, b.toml);
    { std::ofstream(o.output) << a.toml; }
    const ModelConfig loaded = load_model_config(o.output);
    const Constants k = constants_of(loaded);
    for (int j = 0; j < kConstantCount; ++j) {
        EXPECT_GE(k[size_t(j)], kConstantSpecs[size_t(j)].min * (1 - 1e-9)) << kConstantSpecs[size_t(j)].name;
        EXPECT_LE(k[size_t(j)], kConstantSpecs[size_t(j)].max * (1 + 1e-9)) << kConstantSpecs[size_t(j)].name;
        EXPECT_NEAR(k[size_t(j)], a.fitted[size_t(j)], 1e-6 * std::abs(a.fitted[size_t(j)]));
    }
    EXPECT_NE(a.toml.find("skinspace calibrate on synthetic"), std::string::npos);
}

TEST(Calibrate, SpectrumWithTooFewUsableBandsIsRefusedNamingIt) {
    skinspace::testing::TempDir dir;
    const std::string path = write_csv(dir, "short.csv", {400, 450, 500, 550, 600}, {{0.3, 0.35, 0.4, 0.45, 0.5}});
    try {
        // 400-600 nm covers 21 of the fit wavelengths (every 10 nm): refused when 30 are needed.
        prepare_spectra(read_spectra_csv(path), default_fit_wavelengths(), 30);
        FAIL() << "a spectrum with 21 usable bands was accepted at a minimum of 30";
    } catch (const std::invalid_argument& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("'s0'"), std::string::npos) << m;
        EXPECT_NE(m.find("has 21 usable bands"), std::string::npos) << m;
        EXPECT_NE(m.find("need at least 30"), std::string::npos) << m;
    }
}

}  // namespace
