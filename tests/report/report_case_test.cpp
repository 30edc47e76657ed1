// The reports' JSON numbers on a tiny hand-made case, checked against an independent
// computation in the test: its own CIE integration and CIELAB (independent_colorimetry.h), its
// own interpolation, RMS, GFC, angle and metamerism correction, and a brute-force search over
// the table nodes. Shared primitives used as given: SkinTable::spectrum (node spectra),
// ForwardMap::spectrum (the recovered spectrum from the JSON's parameters) and ciede2000
// (tested against Sharma et al.'s data in tests/color).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "color/ciede2000.h"
#include "core/paths.h"
#include "report_fixture.h"
#include "report/gamut_report.h"
#include "report/metamerism_report.h"
#include "report/similarity_report.h"
#include "report_test_case.h"
#include "support/temp_dir.h"

namespace {

using namespace skinspace;
using skinspace::testing::IndependentColorimetry;
using nlohmann::json;

constexpr double kLabTol = 1e-9;       // same double arithmetic in another order
constexpr double kNodeDeTol = 2e-3;   // node colours: stored float Lab vs the float forward batch
constexpr double kSpectralTol = 1e-6;  // metrics from float node spectra, summed in another order
constexpr double kRecoveredTol = 1e-9; // double forward spectrum from the JSON's parameters
constexpr double kIndexTol = 1e-6;     // metamerism index, double colorimetry both sides
constexpr double kPairTol = 2e-3;      // table pairs: node XYZ with float weights in the report

struct Own {
    double rms, gfc, angle;
};
// Own metrics over the bands of `wl` in [lo, hi] where the spectrum was measured.
Own own_metrics(const skinspace::testing::HandCase::Spectrum& m, const std::vector<double>& model_wl,
                const std::vector<double>& model, double lo, double hi) {
    double sq = 0, mm = 0, rr = 0, mr = 0;
    int n = 0;
    for (size_t i = 0; i < m.wl.size(); ++i) {
        if (m.wl[i] < lo || m.wl[i] > hi) continue;
        const double r = IndependentColorimetry::at(model_wl, model, m.wl[i]);
        sq += (m.r[i] - r) * (m.r[i] - r);
        mm += m.r[i] * m.r[i];
        rr += r * r;
        mr += m.r[i] * r;
        ++n;
    }
    const double c = mr / std::sqrt(mm * rr);
    return {std::sqrt(sq / n), c, std::acos(std::min(1.0, c)) * 180 / M_PI};
}

class ReportCase : public ::testing::Test {
protected:
    void SetUp() override {
        m_table = make_report_table(skinspace::testing::report_fixture().table, "maps.h5");
        m_case = skinspace::testing::make_hand_case(*m_table.table, m_dir.file("hand.csv"));
        m_sets = {load_measured_set(m_case.path)};
        m_color = std::make_unique<IndependentColorimetry>(config_dir() + "/data");
    }
    skinspace::testing::TempDir m_dir;
    ReportTable m_table;
    skinspace::testing::HandCase m_case;
    std::vector<MeasuredSet> m_sets;
    std::unique_ptr<IndependentColorimetry> m_color;
};

TEST_F(ReportCase, GamutLabNearestAndCoverageMatchBruteForce) {
    GamutOptions o;
    o.refine = 1;  // the cloud is then exactly the node colours
    const json g = gamut_report(m_table, m_sets, o);
    const json& s = g["sets"][0];
    const SkinTable& t = *m_table.table;
    const Eigen::Vector3d white = m_color->white("D65");
    size_t near = 0;
    for (size_t k = 0; k < m_case.spectra.size(); ++k) {
        const auto& sp = m_case.spectra[k];
        const Eigen::Vector3d lab = IndependentColorimetry::lab(m_color->xyz(sp.wl, sp.r, "D65"), white);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(s["lab"][k][c].get<double>(), lab[c], kLabTol) << sp.name;
        double best = INFINITY;
        for (size_t n = 0; n < t.nodes(); ++n)
            best = std::min(best, ciede2000(lab, Eigen::Vector3d(t.lab[3 * n], t.lab[3 * n + 1], t.lab[3 * n + 2])));
        EXPECT_NEAR(s["nearest_de00"][k].get<double>(), best, kNodeDeTol) << sp.name;
        near += best <= 1.0;
    }
    EXPECT_NEAR(s["coverage_near"].get<double>(), double(near) / 3.0, 1e-12);
    EXPECT_TRUE(s["inside"][0].get<bool>()) << "a node's own spectrum must be inside the gamut";
    EXPECT_FALSE(s["inside"][2].get<bool>()) << "the blue spectrum must be outside";
    // Not 0: the node colours come from the uncompressed spectra, the CSV holds the fixture's
    // 8-component PCA reconstruction (~0.15 dE00 apart on this 20 nm table).
    EXPECT_LT(s["nearest_de00"][0].get<double>(), 0.5);
    EXPECT_GT(s["nearest_de00"][2].get<double>(), 10.0);
    // The default refined cloud contains the nodes: near the gamut (where the kNN shortlist in
    // dE*ab holds the dE00-nearest) never farther than the node search. The blue lies ~28 dE00
    // out, where the shortlist is only an upper bound (gamut_report.h).
    const json g2 = gamut_report(m_table, m_sets);
    for (size_t k = 0; k < 2; ++k)
        EXPECT_LE(g2["sets"][0]["nearest_de00"][k].get<double>(), s["nearest_de00"][k].get<double>() + kNodeDeTol);
    EXPECT_GT(g2["sets"][0]["nearest_de00"][2].get<double>(), 10.0);
}

TEST_F(ReportCase, SimilarityClosestAndRecoveredMetricsMatchOwnComputation) {
    const InverseMap inverse(m_table.forward);
    const json r = similarity_report(m_table, inverse, m_sets);
    const json& s = r["sets"][0];
    const SkinTable& t = *m_table.table;
    const std::vector<double>& twl = t.wavelengths_nm;
    for (size_t k = 0; k < m_case.spectra.size(); ++k) {
        const auto& sp = m_case.spectra[k];
        // Brute-force closest node: least RMS over the measured bands (all inside 380-1000 nm).
        size_t best_node = 0;
        double best = INFINITY;
        std::vector<float> f(t.wavelengths());
        for (size_t n = 0; n < t.nodes(); ++n) {
            t.spectrum(n, f.data());
            const Own o = own_metrics(sp, twl, std::vector<double>(f.begin(), f.end()), 380, 1000);
            if (o.rms < best) {
                best = o.rms;
                best_node = n;
            }
        }
        EXPECT_EQ(s["closest"]["node"][k].get<size_t>(), best_node) << sp.name;
        t.spectrum(best_node, f.data());
        const std::vector<double> closest(f.begin(), f.end());
        for (const char* range : {"vis", "full"}) {
            const Own o = own_metrics(sp, twl, closest, 380, std::string(range) == "vis" ? 780 : 1000);
            EXPECT_NEAR(s["closest"][range]["rms"][k].get<double>(), o.rms, kSpectralTol) << sp.name << " " << range;
            EXPECT_NEAR(s["closest"][range]["gfc"][k].get<double>(), o.gfc, kSpectralTol) << sp.name << " " << range;
            EXPECT_NEAR(s["closest"][range]["angle_deg"][k].get<double>(), o.angle, 1e-3) << sp.name << " " << range;
        }
        // Recovered = o * R(p) with the JSON's p and o.
        const json& p = s["recovered"]["params"][k];
        const SkinParams params{p[0].get<double>(), p[1].get<double>(), p[2].get<double>(), p[3].get<double>(),
                                p[4].get<double>()};
        std::vector<double> rec = m_table.forward->spectrum(params);
        for (double& v : rec) v *= s["recovered"]["occlusion"][k].get<double>();
        for (const char* range : {"vis", "full"}) {
            const Own o = own_metrics(sp, twl, rec, 380, std::string(range) == "vis" ? 780 : 1000);
            EXPECT_NEAR(s["recovered"][range]["rms"][k].get<double>(), o.rms, kRecoveredTol) << sp.name;
            EXPECT_NEAR(s["recovered"][range]["gfc"][k].get<double>(), o.gfc, kRecoveredTol) << sp.name;
        }
    }
    // The node's own spectrum: found exactly, RMS at the float rounding of the written values.
    EXPECT_EQ(s["closest"]["node"][0].get<size_t>(), m_case.node);
    EXPECT_LT(s["closest"]["full"]["rms"][0].get<double>(), 1e-6);
    // Measured only 400-700 nm: both ranges are the same bands.
    EXPECT_EQ(s["closest"]["vis"]["rms"][1].get<double>(), s["closest"]["full"]["rms"][1].get<double>());
}

TEST_F(ReportCase, MetamerismIndicesMatchOwnColorimetry) {
    const InverseMap inverse(m_table.forward);
    MetamerismOptions mo;
    mo.test_illuminants = {"A", "FL11", "LED-B3"};
    const json r = metamerism_report(m_table, &inverse, m_sets, mo);
    const json& s = r["sets"][0];
    const std::vector<double>& twl = m_table.table->wavelengths_nm;
    for (size_t k = 0; k < m_case.spectra.size(); ++k) {
        const auto& sp = m_case.spectra[k];
        const json& p = s["recovered"]["params"][k];
        std::vector<double> rec = m_table.forward->spectrum(
            SkinParams{p[0].get<double>(), p[1].get<double>(), p[2].get<double>(), p[3].get<double>(), p[4].get<double>()});
        for (double& v : rec) v *= s["recovered"]["occlusion"][k].get<double>();
        const Eigen::Vector3d m_ref = m_color->xyz(sp.wl, sp.r, "D65"), r_ref = m_color->xyz(twl, rec, "D65");
        for (const std::string ill : {"A", "FL11", "LED-B3"}) {
            const Eigen::Vector3d w = m_color->white(ill);
            const Eigen::Vector3d m_t = m_color->xyz(sp.wl, sp.r, ill), r_t = m_color->xyz(twl, rec, ill);
            const Eigen::Vector3d corrected(r_t[0] * m_ref[0] / r_ref[0], r_t[1] * m_ref[1] / r_ref[1],
                                            r_t[2] * m_ref[2] / r_ref[2]);
            const double plain = ciede2000(IndependentColorimetry::lab(m_t, w), IndependentColorimetry::lab(r_t, w));
            const double index =
                ciede2000(IndependentColorimetry::lab(m_t, w), IndependentColorimetry::lab(corrected, w));
            EXPECT_NEAR(s["de00"][ill][k].get<double>(), plain, kIndexTol) << sp.name << " " << ill;
            EXPECT_NEAR(s["index"][ill][k].get<double>(), index, kIndexTol) << sp.name << " " << ill;
        }
    }
    // Table pairs: recompute the top pairs' indices from the node spectra.
    const json& pairs = r["pairs"];
    ASSERT_GT(pairs["count"].get<size_t>(), 0u) << "the fixture table should hold D65-matching node pairs";
    ASSERT_FALSE(pairs["top"].empty());
    const SkinTable& t = *m_table.table;
    for (const json& top : pairs["top"]) {
        std::vector<std::vector<double>> spec;
        for (int side = 0; side < 2; ++side) {
            std::vector<float> f(t.wavelengths());
            t.spectrum(top["nodes"][side].get<size_t>(), f.data());
            spec.emplace_back(f.begin(), f.end());
        }
        const Eigen::Vector3d wr = m_color->white("D65");
        const Eigen::Vector3d a_ref = m_color->xyz(twl, spec[0], "D65"), b_ref = m_color->xyz(twl, spec[1], "D65");
        EXPECT_NEAR(top["de00_reference"].get<double>(),
                    ciede2000(IndependentColorimetry::lab(a_ref, wr), IndependentColorimetry::lab(b_ref, wr)), kPairTol);
        EXPECT_LE(top["de00_reference"].get<double>(), mo.match_de00);
        double max_index = 0;
        for (const std::string ill : {"A", "FL11", "LED-B3"}) {
            const Eigen::Vector3d w = m_color->white(ill);
            const Eigen::Vector3d a_t = m_color->xyz(twl, spec[0], ill), b_t = m_color->xyz(twl, spec[1], ill);
            const Eigen::Vector3d corrected(b_t[0] * a_ref[0] / b_ref[0], b_t[1] * a_ref[1] / b_ref[1],
                                            b_t[2] * a_ref[2] / b_ref[2]);
            const double index =
                ciede2000(IndependentColorimetry::lab(a_t, w), IndependentColorimetry::lab(corrected, w));
            EXPECT_NEAR(top["index"][ill].get<double>(), index, kPairTol) << ill;
            max_index = std::max(max_index, index);
        }
        EXPECT_NEAR(top["max_index"].get<double>(), max_index, kPairTol);
    }
}

TEST(ReportInputs, SetEntirelyOutsideTheColorimetricRangeIsRefusedSayingSo) {
    skinspace::testing::TempDir dir;
    const std::string path = dir.file("nir.csv");
    std::ofstream(path) << "wavelength_nm,a,b\n800,0.3,0.4\n900,0.35,0.45\n1000,0.4,\n";
    try {
        load_measured_set(path);
        FAIL() << "accepted a set measured only at 800-1000 nm";
    } catch (const std::runtime_error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find(path + ": measured set covers 800-1000 nm, entirely outside 380-780 nm"), std::string::npos)
            << msg;
    }
}

}  // namespace
