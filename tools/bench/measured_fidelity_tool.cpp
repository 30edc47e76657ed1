// measured_fidelity_tool: how well RGB -> `invert` -> `forward --spectrum` reproduces measured
// skin (issue 14's table), per measured set, for one table and for the mean-measured-spectrum
// baseline.
//
// usage: measured_fidelity_tool [--table T=lut/default.h5] [--data DIR=../shared/data/measured]
//                               [--sets a.csv,b.csv,...] [--prior table|typical]
//                               [--cv-tables t0.h5,t1.h5,...] [--cache FILE]
//
// --prior: the inverse's prior (inverse_map.h): the table's skin prior (default) or MODEL.md's
// typical box. --cv-tables: K tables baked from `calibrate --fold-models` (fold f's constants and
// skin prior fitted without the first set's spectra i with i mod K = f): adds a row for the
// first set where spectrum i is recovered with table i mod K, so that its figures are held out
// end to end (tools/bench/calibrated_cv.sh). --cache: invert through that RGB cache of the table
// (its default refinement, as `invert --method cache` and a texture) instead of the fit; the
// CV row stays on the fit (its fold tables have no caches).
//
// Sets (default): nist_skin_half_a.csv (NIST, odd-numbered subjects S001, S003, ... = "half A";
// the even half is held back by whoever distributed the files), iset_hyspex_faces_cheek.csv,
// iset_vrhel_skin.csv. Per spectrum, exactly what report similarity does: XYZ of the measured
// spectrum (D65, 2-degree, its own grid, filled values) -> linear sRGB -> InverseMap (default
// options) -> o * R(p) (table grid), compared on the measured bands:
//   rms_400_700   RMS reflectance over the measured bands in 400-700 nm;
//   nir_850_950   median over the measured bands of recovered / measured (also 750-850);
//   de00_A        CIEDE2000 between measured and recovered under illuminant A (2-degree, CIELAB
//                 relative to A's white; no metamerism correction).
// Printed: the median over the set of each. Baseline row: the mean of the NIST half A spectra
// (measured_baseline.h), scaled to each target's D65 Y; on NIST half A itself it is the
// leave-one-out mean (the spectrum compared never enters its own baseline). For the other sets
// also the leave-one-out mean of the set itself (same instrument: the harder baseline to beat).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/color_matcher.h"
#include "core/paths.h"
#include "inverse/rgb_cache.h"
#include "report/measured_baseline.h"
#include "report/report_inputs.h"
#include "report/spectral_metrics.h"

using namespace skinspace;

namespace {

struct Row {
    double rms = NAN, nir = NAN, red = NAN, de_a = NAN;
};

// Medians of the four figures for model spectra `model` (n x W on grid_nm) against set m.
Row figures(const MeasuredSpectra& m, const std::vector<std::vector<double>>& model, const std::vector<double>& grid_nm) {
    const ColorMatcher a_m(m.wavelength_nm, "A", "2"), a_t(grid_nm, "A", "2");
    std::vector<double> at_nm(m.wavelength_nm);
    for (double& w : at_nm) w = std::clamp(w, grid_nm.front(), grid_nm.back());
    const LinearResampler resample(grid_nm, at_nm);
    std::vector<double> rms, nir, red, de;
    for (size_t s = 0; s < m.size(); ++s) {
        const std::vector<double> at = resample.apply(model[s]);
        const std::vector<bool> vis = measured_bands(m, s, 400, 700), full = measured_bands(m, s, grid_nm.front(), grid_nm.back());
        rms.push_back(spectral_metrics(m.values[s], at, vis).rms);
        nir.push_back(band_ratio(m.wavelength_nm, m.values[s], at, full, kNirBandLoNm, kNirBandHiNm));
        red.push_back(band_ratio(m.wavelength_nm, m.values[s], at, full, kRedEdgeLoNm, kRedEdgeHiNm));
        const Eigen::Vector3d xm = a_m.xyz(m.values[s]), xr = a_t.xyz(model[s]);
        de.push_back(ciede2000(xyz_to_lab(xm, a_m.white_xyz()), xyz_to_lab(xr, a_t.white_xyz())));
    }
    return {quantile(rms, 0.5), quantile(nir, 0.5), quantile(red, 0.5), quantile(de, 0.5)};
}

void print_row(const char* set, size_t n, const char* model, const Row& r) {
    std::printf("%-30s %4zu  %-34s %8.4f %8.3f %8.3f %8.3f\n", set, n, model, r.rms, r.red, r.nir, r.de_a);
}

MeasuredSpectra subset(const MeasuredSpectra& m, size_t k, size_t folds) {
    MeasuredSpectra out;
    out.path = m.path;
    out.wavelength_nm = m.wavelength_nm;
    for (size_t s = k; s < m.size(); s += folds) {
        out.names.push_back(m.names[s]);
        out.values.push_back(m.values[s]);
        out.measured.push_back(m.measured[s]);
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    std::string prior = "table";
    std::vector<std::string> cv_tables;
    std::string table_path, cache_path, data = std::string(SKINSPACE_SOURCE_DIR) + "/../shared/data/measured";
    std::vector<std::string> files = {"nist_skin_half_a.csv", "iset_hyspex_faces_cheek.csv", "iset_vrhel_skin.csv"};
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--table" && i + 1 < argc) table_path = argv[++i];
        else if (a == "--data" && i + 1 < argc) data = argv[++i];
        else if (a == "--cache" && i + 1 < argc) cache_path = argv[++i];
        else if (a == "--sets" && i + 1 < argc) {
            files.clear();
            std::stringstream ss(argv[++i]);
            for (std::string f; std::getline(ss, f, ',');) files.push_back(f);
        } else if (a == "--prior" && i + 1 < argc) prior = argv[++i];
        else if (a == "--cv-tables" && i + 1 < argc) {
            std::stringstream ss(argv[++i]);
            for (std::string f; std::getline(ss, f, ',');) cv_tables.push_back(f);
        } else {
            std::fprintf(stderr, "usage: %s [--table T] [--data DIR] [--sets a.csv,b.csv] [--prior table|typical] "
                                 "[--cv-tables t0.h5,...] [--cache FILE]\n", argv[0]);
            return 2;
        }
    }
    try {
        const ReportTable t = load_report_table(table_path);
        InverseOptions io;
        io.prior_source = parse_prior_source(prior);
        const InverseMap inverse(t.forward, io);
        std::optional<RgbCache> cache;
        if (!cache_path.empty()) cache = RgbCache::load(cache_path, *t.table, &inverse);
        const std::vector<double>& grid = t.table->wavelengths_nm;
        std::vector<MeasuredSet> sets;
        for (const std::string& f : files) sets.push_back(load_measured_set(data + "/" + f));
        // Baseline source: the first set (NIST half A by default).
        const MeasuredSpectra& base_src = sets.front().spectra;
        const MeanSpectrum base_mean = mean_measured_spectrum({&base_src}, {sets.front().label}, grid);
        std::printf("table %s\nprior: %s\ninverse: %s\n", t.path.c_str(), describe_prior(*t.table, io.prior_source).c_str(),
                    cache ? ("RGB cache " + cache_path + " (refine untrusted)").c_str() : "fit (FLANN + Levenberg-Marquardt)");
        std::printf("baseline: mean of %s (%zu spectra), scaled to each target's D65 Y; "
                    "leave-one-out on %s itself\n\n",
                    sets.front().label.c_str(), base_mean.spectra, sets.front().label.c_str());
        std::printf("%-30s %4s  %-34s %8s %8s %8s %8s\n", "set", "n", "model", "rms_vis", "r750-850", "r850-950",
                    "dE00_A");
        for (size_t k = 0; k < sets.size(); ++k) {
            const MeasuredSpectra& m = sets[k].spectra;
            const RecoveredSet rec = recover_spectra(inverse, m, cache ? &*cache : nullptr);
            std::vector<std::vector<double>> model(m.size()), base(m.size()), own(m.size());
            for (size_t s = 0; s < m.size(); ++s) {
                model[s].resize(grid.size());
                for (size_t i = 0; i < grid.size(); ++i) model[s][i] = rec.spectra(Eigen::Index(s), Eigen::Index(i));
                const MeanSpectrum mean =
                    k == 0 ? mean_measured_spectrum({&base_src}, {sets[0].label}, grid, {{0, s}}) : base_mean;
                const double f = rec.xyz_d65(Eigen::Index(s), 1) / mean_spectrum_y_d65(mean);
                base[s] = mean.reflectance;
                for (double& v : base[s]) v *= f;
                const MeanSpectrum own_mean = mean_measured_spectrum({&m}, {sets[k].label}, grid, {{0, s}});
                const double g = rec.xyz_d65(Eigen::Index(s), 1) / mean_spectrum_y_d65(own_mean);
                own[s] = own_mean.reflectance;
                for (double& v : own[s]) v *= g;
            }
            print_row(sets[k].label.c_str(), m.size(), "RGB->invert->forward", figures(m, model, grid));
            print_row(sets[k].label.c_str(), m.size(), k == 0 ? "mean spectrum (leave-one-out)" : "mean spectrum",
                      figures(m, base, grid));
            if (k != 0) print_row(sets[k].label.c_str(), m.size(), "mean own set (leave-one-out)", figures(m, own, grid));
        }
        if (!cv_tables.empty()) {
            // Held out end to end: spectrum i of the first set through the table of fold i mod K.
            const MeasuredSpectra& m = sets.front().spectra;
            const size_t folds = cv_tables.size();
            std::vector<std::vector<double>> model(m.size());
            std::vector<double> cv_grid;
            for (size_t f = 0; f < folds; ++f) {
                const ReportTable tf = load_report_table(cv_tables[f]);
                if (f == 0) cv_grid = tf.table->wavelengths_nm;
                else if (tf.table->wavelengths_nm != cv_grid)
                    throw std::invalid_argument(cv_tables[f] + ": wavelengths differ from " + cv_tables[0]);
                const InverseMap inv(tf.forward, io);
                const RecoveredSet rec = recover_spectra(inv, subset(m, f, folds));
                for (size_t j = 0, s = f; s < m.size(); ++j, s += folds) {
                    model[s].resize(cv_grid.size());
                    for (size_t i = 0; i < cv_grid.size(); ++i)
                        model[s][i] = rec.spectra(Eigen::Index(j), Eigen::Index(i));
                }
            }
            char label[64];
            std::snprintf(label, sizeof label, "RGB->invert->forward, %zu-fold CV", folds);
            print_row(sets.front().label.c_str(), m.size(), label, figures(m, model, cv_grid));
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "measured_fidelity_tool: %s\n", e.what());
        return 1;
    }
    return 0;
}
