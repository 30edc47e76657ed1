// The NIR band ratio, the mean-measured-spectrum baseline (report/measured_baseline.h) and their
// rows in the similarity report, against computations done here: hand-made spectra whose ratios
// and means are known by construction, and the report's baseline recomputed from the other set.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "color/color_matcher.h"
#include "report/measured_baseline.h"
#include "report/similarity_report.h"
#include "report_fixture.h"
#include "support/temp_dir.h"

namespace {

using namespace skinspace;
using nlohmann::json;

constexpr double kExact = 1e-12;        // same arithmetic, no rounding beyond double
constexpr double kCsvRoundTrip = 1e-7;  // values written to CSV with 9 significant digits
constexpr double kFloatTable = 1e-5;    // node spectra stored as float

MeasuredSpectra make_spectra(std::vector<double> wl, std::vector<std::vector<double>> v) {
    MeasuredSpectra m;
    m.wavelength_nm = std::move(wl);
    for (size_t s = 0; s < v.size(); ++s) {
        m.names.push_back("s" + std::to_string(s));
        m.measured.emplace_back(m.wavelength_nm.size(), true);
    }
    m.values = std::move(v);
    return m;
}

TEST(BandRatio, MedianOfModelOverMeasuredInsideTheBandOnly) {
    const std::vector<double> wl = {800, 840, 850, 900, 950, 960};
    const std::vector<double> m = {0.5, 0.5, 0.5, 0.6, 0.4, 0.5};
    // 1.2 x inside 850-950, 0.5 x outside: the outside bands must not count.
    const std::vector<double> r = {0.25, 0.25, 0.60, 0.72, 0.48, 0.25};
    const std::vector<bool> all(wl.size(), true);
    EXPECT_NEAR(band_ratio(wl, m, r, all, kNirBandLoNm, kNirBandHiNm), 1.2, kExact);
    // An unmeasured band is skipped: with 900 nm masked and 950 set to 1.5x, the median of
    // {1.2, 1.5} is 1.35.
    std::vector<bool> use = all;
    use[3] = false;
    std::vector<double> r2 = r;
    r2[4] = 0.6;
    EXPECT_NEAR(band_ratio(wl, m, r2, use, kNirBandLoNm, kNirBandHiNm), 1.35, kExact);
    // No band in range: NaN (a 400-700 nm set has no NIR ratio).
    EXPECT_TRUE(std::isnan(band_ratio(wl, m, r, all, 400, 700)));
    EXPECT_THROW(band_ratio(wl, m, {0.1}, all, 850, 950), std::invalid_argument);
}

TEST(MeanMeasuredSpectrum, AveragesWhereCoveredHoldsBeyondAndLeavesOneOut) {
    // Spectrum 0 covers 400-600, spectrum 1 covers 500-700 (its 400 nm value is filled).
    MeasuredSpectra m = make_spectra({400, 500, 600, 700}, {{0.2, 0.4, 0.6, 0.6}, {0.1, 0.1, 0.3, 0.5}});
    m.measured[0][3] = false;
    m.measured[1][0] = false;
    const std::vector<double> grid = {380, 450, 550, 650, 700, 720};
    const MeanSpectrum mean = mean_measured_spectrum({&m}, {"set"}, grid);
    EXPECT_EQ(mean.spectra, 2u);
    EXPECT_NEAR(mean.reflectance[1], 0.3, kExact);               // 450: spectrum 0 only
    EXPECT_NEAR(mean.reflectance[2], (0.5 + 0.2) / 2, kExact);   // 550: both, interpolated
    EXPECT_NEAR(mean.reflectance[3], 0.4, kExact);               // 650: spectrum 1 only
    EXPECT_NEAR(mean.reflectance[4], 0.5, kExact);               // 700: spectrum 1 only
    EXPECT_NEAR(mean.reflectance[0], 0.3, kExact);               // 380 held at 450
    EXPECT_NEAR(mean.reflectance[5], 0.5, kExact);               // 720 held at 700
    EXPECT_EQ(mean.held_nm, (std::vector<double>{380, 720}));
    const MeanSpectrum loo = mean_measured_spectrum({&m}, {"set"}, grid, {{0, 1}});
    EXPECT_EQ(loo.spectra, 1u);
    EXPECT_NEAR(loo.reflectance[2], 0.5, kExact);
    EXPECT_THROW(mean_measured_spectrum({&m}, {"set"}, grid, {{0, 0}, {0, 1}}), std::invalid_argument);
}

void write_csv(const std::string& path, const std::vector<double>& wl, const std::vector<std::vector<double>>& v) {
    std::ofstream f(path);
    f << "wavelength_nm";
    for (size_t s = 0; s < v.size(); ++s) f << ",s" << s;
    f << "\n";
    f.precision(9);
    for (size_t i = 0; i < wl.size(); ++i) {
        f << wl[i];
        for (const auto& sp : v) f << "," << sp[i];
        f << "\n";
    }
}

TEST(SimilarityBaseline, RowIsTheOtherSetsMeanScaledToY) {
    const ReportTable t = make_report_table(skinspace::testing::report_fixture().table, "maps.h5");
    const SkinTable& table = *t.table;
    const std::vector<double>& twl = table.wavelengths_nm;  // 380-1000 nm, 20 nm
    auto node = [&](size_t n, double scale) {
        std::vector<float> f(table.wavelengths());
        table.spectrum(n, f.data());
        std::vector<double> v(f.begin(), f.end());
        for (double& x : v) x *= scale;
        return v;
    };
    skinspace::testing::TempDir dir;
    const std::vector<std::vector<double>> a = {node(table.nodes() / 2, 1.0), node(table.nodes() / 5, 0.9)};
    const std::vector<std::vector<double>> b = {node(table.nodes() / 3, 0.8), node(table.nodes() / 7, 1.1)};
    write_csv(dir.file("a.csv"), twl, a);
    write_csv(dir.file("b.csv"), twl, b);
    const std::vector<MeasuredSet> sets = {load_measured_set(dir.file("a.csv")), load_measured_set(dir.file("b.csv"))};
    const InverseMap inverse(t.forward);
    const json r = similarity_report(t, inverse, sets, {});
    const json& s = r["sets"][0];
    EXPECT_NE(s["baseline"]["fit_on"].get<std::string>().find("b"), std::string::npos);
    // Own baseline for set a: mean of b's spectra, scaled to each target's D65 Y.
    const ColorMatcher d65(twl, "D65", "2");
    std::vector<double> mean(twl.size());
    for (size_t i = 0; i < twl.size(); ++i) mean[i] = (b[0][i] + b[1][i]) / 2;
    const double y_mean = d65.xyz(mean)(1);
    for (size_t k = 0; k < a.size(); ++k) {
        const double f = d65.xyz(a[k])(1) / y_mean;
        double sq = 0, ratio_n = 0;
        std::vector<double> ratios;
        for (size_t i = 0; i < twl.size(); ++i) {
            const double e = a[k][i] - f * mean[i];
            sq += e * e;
            ratio_n += 1;
            if (twl[i] >= kNirBandLoNm && twl[i] <= kNirBandHiNm) ratios.push_back(f * mean[i] / a[k][i]);
        }
        std::sort(ratios.begin(), ratios.end());
        const double median = ratios.size() % 2 ? ratios[ratios.size() / 2]
                                                : (ratios[ratios.size() / 2 - 1] + ratios[ratios.size() / 2]) / 2;
        EXPECT_NEAR(s["baseline"]["full"]["rms"][k].get<double>(), std::sqrt(sq / ratio_n), kCsvRoundTrip);
        EXPECT_NEAR(s["baseline"]["full"]["nir_850_950"][k].get<double>(), median, kCsvRoundTrip);
    }
    // Recovered NIR ratio: o * R(p) from the JSON's p and o over the measured spectrum, median
    // over the 850-950 nm bands (the measured grid is the table grid here).
    for (size_t k = 0; k < a.size(); ++k) {
        const json& p = s["recovered"]["params"][k];
        const SkinParams params{p[0].get<double>(), p[1].get<double>(), p[2].get<double>(), p[3].get<double>(),
                                p[4].get<double>()};
        const std::vector<double> rec = t.forward->spectrum(params);
        const double o = s["recovered"]["occlusion"][k].get<double>();
        std::vector<double> ratios;
        for (size_t i = 0; i < twl.size(); ++i)
            if (twl[i] >= kNirBandLoNm && twl[i] <= kNirBandHiNm) ratios.push_back(o * rec[i] / a[k][i]);
        std::sort(ratios.begin(), ratios.end());
        EXPECT_EQ(ratios.size(), 5u);  // 860, 880, 900, 920, 940
        EXPECT_NEAR(s["recovered"]["full"]["nir_850_950"][k].get<double>(), ratios[2], kCsvRoundTrip);
    }
    // The closest node of a node's own spectrum is that node: ratio 1 to float rounding.
    EXPECT_NEAR(s["closest"]["full"]["nir_850_950"][0].get<double>(), 1.0, kFloatTable);
    EXPECT_TRUE(s["summary"]["baseline"]["full"].contains("nir_850_950"));
    // One set alone: leave-one-out within it, and said so.
    const json one = similarity_report(t, inverse, {sets[0]}, {});
    EXPECT_NE(one["sets"][0]["baseline"]["fit_on"].get<std::string>().find("leave-one-out"), std::string::npos);
    const double f0 = d65.xyz(a[0])(1) / d65.xyz(a[1])(1);
    double sq = 0;
    for (size_t i = 0; i < twl.size(); ++i) sq += std::pow(a[0][i] - f0 * a[1][i], 2);
    EXPECT_NEAR(one["sets"][0]["baseline"]["full"]["rms"][0].get<double>(), std::sqrt(sq / double(twl.size())),
                kCsvRoundTrip);
}

}  // namespace
