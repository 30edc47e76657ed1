// Tests for src/color/color_matcher.h: the CIE reference whites (the acceptance figures), Y = 1
// and L* = 100 for a perfect reflector on every kind of grid, observer and illuminant, the
// exact 5 nm CIE sum, the batch API, and the errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/temp_dir.h"
#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/color_matcher.h"
#include "color/spectra_csv.h"
#include "color/srgb.h"
#include "core/paths.h"
#include "core/wavelength_grid.h"

namespace skinspace {
namespace {

const char* const kAllIlluminants[] = {"D65", "D50", "A", "FL2", "FL7", "FL11",
                                         "LED-B1", "LED-B2", "LED-B3", "LED-B4", "LED-B5", "LED-V1"};

// An irregular grid like the HySpex camera's (~3.57 nm steps, centres rounded to integer nm),
// 415-950 nm.
std::vector<double> hyspex_like_grid() {
    std::vector<double> g;
    for (int i = 0; i < 151; ++i) g.push_back(std::round(415.0 + i * 535.0 / 150.0));
    return g;
}

std::vector<std::vector<double>> test_grids() {
    return {uniform_grid_nm(380, 1000, 2), uniform_grid_nm(380, 780, 5),
            uniform_grid_nm(380, 780, 1),  uniform_grid_nm(380, 780, 10),
            uniform_grid_nm(400, 700, 10), hyspex_like_grid(),
            {300.0, 450.0, 555.5, 601.25, 790.0, 1000.0}};
}

std::string describe(const std::vector<double>& g) {
    return std::to_string(g.size()) + " samples " + std::to_string(g.front()) + "-" +
           std::to_string(g.back()) + " nm";
}

void print_white(const char* what, const Eigen::Vector3d& w) {
    std::printf("[ figure   ] %s white = (%.6f, %.6f, %.6f)\n", what, w.x(), w.y(), w.z());
}

TEST(ColorMatcher, D65TwoDegreeWhiteOn5nmGridMatchesCie) {
    // CIE 15:2004 Table T.3 / ASTM E308: D65, 2-degree: (95.047, 100, 108.883).
    constexpr double kTol = 1e-4;
    const ColorMatcher m(uniform_grid_nm(380, 780, 5), "D65", "2");
    print_white("D65/2deg 5nm grid", m.white_xyz());
    EXPECT_NEAR(m.white_xyz().x(), 0.95047, kTol);
    EXPECT_NEAR(m.white_xyz().y(), 1.00000, 1e-15);
    EXPECT_NEAR(m.white_xyz().z(), 1.08883, kTol);
}

TEST(ColorMatcher, D65TwoDegreeWhiteOn1nmGridMatchesCie) {
    constexpr double kTol = 5e-4;
    for (IntegrationRule rule : {IntegrationRule::cie_5nm, IntegrationRule::resample_1nm}) {
        const ColorMatcher m(uniform_grid_nm(380, 780, 1), load_illuminant("D65"),
                             load_observer("2"), rule);
        print_white(rule == IntegrationRule::cie_5nm ? "D65/2deg 1nm grid (cie_5nm rule)"
                                                     : "D65/2deg 1nm grid (resample_1nm rule)",
                    m.white_xyz());
        EXPECT_NEAR(m.white_xyz().x(), 0.95047, kTol);
        EXPECT_NEAR(m.white_xyz().z(), 1.08883, kTol);
    }
}

TEST(ColorMatcher, D65TenDegreeWhiteMatchesCie) {
    // CIE 15:2004 Table T.3: D65, 10-degree: (94.811, 100, 107.304).
    constexpr double kTol = 1e-3;
    const ColorMatcher m(uniform_grid_nm(380, 1000, 2), "D65", "10");
    print_white("D65/10deg", m.white_xyz());
    EXPECT_NEAR(m.white_xyz().x(), 0.94811, kTol);
    EXPECT_NEAR(m.white_xyz().z(), 1.07304, kTol);
}

TEST(ColorMatcher, IlluminantATwoDegreeWhiteMatchesCie) {
    // CIE 15:2004 Table T.3: A, 2-degree: (109.850, 100, 35.585).
    constexpr double kTol = 1e-3;
    const ColorMatcher m(uniform_grid_nm(380, 1000, 2), "A", "2");
    print_white("A/2deg", m.white_xyz());
    EXPECT_NEAR(m.white_xyz().x(), 1.09850, kTol);
    EXPECT_NEAR(m.white_xyz().z(), 0.35585, kTol);
}

TEST(ColorMatcher, SrgbWhiteConstantMatchesTables) {
    // srgb.h hard-codes the realised D65/2-degree white; it must be what the tables give.
    constexpr double kTol = 1e-12;
    const ColorMatcher m(uniform_grid_nm(380, 1000, 2), "D65", "2");
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(m.white_xyz()[i], srgb_white_xyz()[i], kTol) << i;
}

TEST(ColorMatcher, PerfectReflectorIsWhiteOnEveryGridObserverIlluminant) {
    constexpr double kYTol = 1e-14;
    constexpr double kLabTol = 1e-9;
    constexpr double kWhiteTol = 1e-12;  // same white whatever the grid
    constexpr double kRgbTol = 1e-4;
    for (const char* obs_name : {"2", "10"}) {
        const Observer obs = load_observer(obs_name);
        for (const char* ill_name : kAllIlluminants) {
            const Illuminant ill = load_illuminant(ill_name);
            Eigen::Vector3d first_white = Eigen::Vector3d::Zero();
            for (const std::vector<double>& g : test_grids()) {
                const ColorMatcher m(g, ill, obs);
                const Eigen::Vector3d xyz = m.xyz(std::vector<double>(g.size(), 1.0));
                const Eigen::Vector3d lab = xyz_to_lab(xyz, m.white_xyz());
                SCOPED_TRACE(std::string(ill_name) + "/" + obs_name + " on " + describe(g));
                EXPECT_NEAR(xyz.y(), 1.0, kYTol);
                EXPECT_NEAR(lab.x(), 100.0, kLabTol);
                EXPECT_NEAR(lab.y(), 0.0, kLabTol);
                EXPECT_NEAR(lab.z(), 0.0, kLabTol);
                if (first_white.isZero()) first_white = m.white_xyz();
                EXPECT_NEAR((m.white_xyz() - first_white).cwiseAbs().maxCoeff(), 0.0, kWhiteTol);
                if (std::string(ill_name) == "D65" && std::string(obs_name) == "2") {
                    const Eigen::Vector3d rgb = xyz_to_linear_srgb(xyz);
                    EXPECT_NEAR(rgb.x(), 1.0, kRgbTol);
                    EXPECT_NEAR(rgb.y(), 1.0, kRgbTol);
                    EXPECT_NEAR(rgb.z(), 1.0, kRgbTol);
                }
            }
        }
    }
}

TEST(ColorMatcher, FiveNmGridGivesTheDirectCieSum) {
    // On the 5 nm grid the rule is exactly XYZ = sum R S cmf / sum S ybar at the table points.
    constexpr double kTol = 1e-14;
    const std::vector<double> g = uniform_grid_nm(380, 780, 5);
    const Illuminant ill = load_illuminant("D65");
    const Observer obs = load_observer("2");
    std::vector<double> r(g.size());
    for (size_t i = 0; i < g.size(); ++i) r[i] = 0.3 + 0.2 * std::sin(g[i] / 37.0);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    double norm = 0.0;
    for (size_t i = 0; i < g.size(); ++i) {
        sum += r[i] * ill.relative_power[i] * obs.at(g[i]);
        norm += ill.relative_power[i] * obs.at(g[i]).y();
    }
    const Eigen::Vector3d xyz = ColorMatcher(g, ill, obs).xyz(r);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(xyz[k], sum[k] / norm, kTol) << k;
}

TEST(ColorMatcher, FinerGridSampledFromSameSpectrumAgrees) {
    // A 1 nm or 2.5 nm grid holds the 5 nm points, so the same underlying spectrum gives the
    // same XYZ as on the 5 nm grid.
    constexpr double kTol = 1e-13;
    auto spectrum = [](double nm) { return 0.25 + 0.2 * std::cos(nm / 23.0); };
    auto xyz_on = [&](const std::vector<double>& g) {
        std::vector<double> r;
        for (double nm : g) r.push_back(spectrum(nm));
        return ColorMatcher(g, "D65", "2").xyz(r);
    };
    const Eigen::Vector3d ref = xyz_on(uniform_grid_nm(380, 780, 5));
    for (double step : {1.0, 2.5}) {
        const Eigen::Vector3d xyz = xyz_on(uniform_grid_nm(380, 780, step));
        EXPECT_NEAR((xyz - ref).cwiseAbs().maxCoeff(), 0.0, kTol) << "step " << step;
    }
}

TEST(ColorMatcher, SamplesBeyond780nmHaveZeroWeight) {
    const std::vector<double> g = uniform_grid_nm(380, 1000, 2);
    const ColorMatcher m(g, "D65", "2");
    for (size_t i = 0; i < g.size(); ++i)
        if (g[i] > 780.0) {
            EXPECT_EQ(m.weights().row(Eigen::Index(i)).norm(), 0.0) << g[i] << " nm";
        }
    EXPECT_TRUE(m.extrapolation_note().empty());
}

TEST(ColorMatcher, PartialGridReportsHeldEnds) {
    const ColorMatcher m(uniform_grid_nm(400, 700, 10), "D65", "2");
    EXPECT_EQ(m.extrapolation_note(),
              "380-400 nm held at the 400 nm value; 700-780 nm held at the 700 nm value");
}

TEST(ColorMatcher, BatchEqualsSingleAndFloatIsClose) {
    constexpr double kDoubleTol = 1e-15;
    constexpr double kFloatTol = 1e-6;
    const std::vector<double> g = uniform_grid_nm(380, 1000, 2);
    const ColorMatcher m(g, "D65", "2");
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    Eigen::MatrixXd spectra(7, Eigen::Index(g.size()));
    for (Eigen::Index i = 0; i < spectra.size(); ++i) spectra.data()[i] = u(rng);
    const Eigen::MatrixX3d batch = m.xyz(spectra);
    const Eigen::MatrixX3f batch_f = m.xyz(Eigen::MatrixXf(spectra.cast<float>()));
    for (Eigen::Index s = 0; s < spectra.rows(); ++s) {
        const Eigen::VectorXd row = spectra.row(s).transpose();
        const Eigen::Vector3d single = m.xyz(row.data(), size_t(row.size()));
        EXPECT_NEAR((batch.row(s).transpose() - single).cwiseAbs().maxCoeff(), 0.0, kDoubleTol);
        EXPECT_NEAR((batch_f.row(s).cast<double>().transpose() - single).cwiseAbs().maxCoeff(), 0.0,
                    kFloatTol);
    }
}

TEST(ColorMatcher, BatchOfGreySpectraHasTheirReflectanceAsY) {
    // Speed is measured in tools/bench/color_bench.cpp; here only the batch result.
    const std::vector<double> g = uniform_grid_nm(380, 1000, 2);
    const ColorMatcher m(g, "D65", "2");
    const Eigen::MatrixXf spectra = Eigen::MatrixXf::Constant(2000, Eigen::Index(g.size()), 0.5f);
    const Eigen::MatrixX3f xyz = m.xyz(spectra);
    EXPECT_NEAR(xyz(1999, 1), 0.5f, 1e-5f);
    EXPECT_NEAR(xyz(0, 0), 0.5f * float(m.white_xyz()(0)), 1e-5f);
}

TEST(ColorMatcher, RulesAgreeOnMeasuredSkinSpectra) {
    // The 5 nm rule vs 1 nm resampling on real skin spectra: the difference is the price of the
    // CIE-exact white; it must stay far below a just-noticeable difference.
    const std::string path = testing::root() + "/../shared/data/measured/iset_hyspex_faces_cheek.csv";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "measured spectra not found: " << path;
    constexpr double kMaxDe00 = 0.1;
    const MeasuredSpectra spectra = read_spectra_csv(path);
    const ColorMatcher a(spectra.wavelength_nm, load_illuminant("D65"), load_observer("2"),
                         IntegrationRule::cie_5nm);
    const ColorMatcher b(spectra.wavelength_nm, load_illuminant("D65"), load_observer("2"),
                         IntegrationRule::resample_1nm);
    const Eigen::MatrixX3d xa = a.xyz(spectra.rows()), xb = b.xyz(spectra.rows());
    double worst = 0.0;
    for (Eigen::Index s = 0; s < xa.rows(); ++s)
        worst = std::max(worst, ciede2000(xyz_to_lab(xa.row(s).transpose(), a.white_xyz()),
                                          xyz_to_lab(xb.row(s).transpose(), b.white_xyz())));
    std::printf("[ figure   ] HySpex skin: max dE00(cie_5nm, resample_1nm) = %.4f over %zu spectra\n",
                worst, spectra.size());
    EXPECT_LT(worst, kMaxDe00);
}

TEST(ColorMatcher, RejectsBadGridsAndSizes) {
    EXPECT_THROW(ColorMatcher(std::vector<double>{}, "D65", "2"), std::invalid_argument);
    EXPECT_THROW(ColorMatcher(std::vector<double>{500, 500, 510}, "D65", "2"), std::invalid_argument);
    EXPECT_THROW(ColorMatcher(std::vector<double>{500, 490}, "D65", "2"), std::invalid_argument);
    try {
        ColorMatcher(std::vector<double>{800, 900, 1000}, "D65", "2");
        FAIL() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("800-1000 nm has no sample inside 380-780"),
                  std::string::npos)
            << e.what();
    }
    const ColorMatcher m(uniform_grid_nm(380, 780, 5), "D65", "2");
    EXPECT_THROW(m.xyz(std::vector<double>(80, 1.0)), std::invalid_argument);
    EXPECT_THROW(m.xyz(Eigen::MatrixXd::Ones(2, 82)), std::invalid_argument);
    EXPECT_THROW(ColorMatcher(uniform_grid_nm(380, 780, 5), "D66", "2"), std::invalid_argument);
}

}  // namespace
}  // namespace skinspace
