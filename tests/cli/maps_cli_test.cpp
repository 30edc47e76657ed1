// The forward and invert commands as a user runs them, on a tiny table baked by the CLI.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <memory>
#include <sstream>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/srgb.h"
#include "core/csv_table.h"
#include "support/cli.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

constexpr int kWavelengths = 32;  // 380:1000:20

// The values of a named column of a CSV the CLI wrote (the first column is CsvTable::x).
std::vector<double> column(const CsvTable& t, const std::string& name) {
    if (t.names[0] == name) return t.x;
    return t.columns[t.column(name)];
}

CsvTable read_output(const std::string& path) { return read_csv_table(path, CsvReadOptions{false, false}); }

std::string q(const std::string& s) { return "'" + s + "'"; }

Eigen::Vector3d lab_of_linear_srgb(const Eigen::Vector3d& rgb) {
    return xyz_to_lab(linear_srgb_to_xyz(rgb), srgb_white_xyz());
}

// One tiny table for the whole suite: 4/2/4/3/3 nodes, 32 wavelengths, 3000 walks.
class MapsCli : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        s_dir = std::make_unique<testing::TempDir>();
        std::string cfg = s_dir->file("bake.toml");
        std::ofstream(cfg) << "[bake]\nmodel = \"" << testing::root() << "/config/model.toml\"\nseed = 5\n"
                           << "walks = 3000\npca_components = 4\nwavelengths = \"380:1000:20\"\n"
                           << "[grid.melanin]\nnodes = 4\nwarp = \"cbrt\"\n"
                           << "[grid.eumelanin_ratio]\nnodes = 2\nwarp = \"linear\"\n"
                           << "[grid.blood]\nnodes = 4\nwarp = \"quartic_root\"\n"
                           << "[grid.oxygenation]\nnodes = 3\nwarp = \"linear\"\n"
                           << "[grid.thickness_um]\nnodes = 3\nwarp = \"sqrt\"\n";
        s_table = s_dir->file("t.h5");
        auto r = run_cli("bake --quiet --config " + q(cfg) + " -o " + q(s_table), s_dir->path());
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    static void TearDownTestSuite() { s_dir.reset(); }

    // Writes `text` to a file of this test's dir and returns its path.
    std::string write(const std::string& name, const std::string& text) {
        std::string p = m_dir.file(name);
        std::ofstream(p) << text;
        return p;
    }
    testing::CliResult cli(const std::string& args) { return run_cli(args + " --table " + q(s_table), m_dir.path()); }

    static std::unique_ptr<testing::TempDir> s_dir;
    static std::string s_table;
    testing::TempDir m_dir;
};
std::unique_ptr<testing::TempDir> MapsCli::s_dir;
std::string MapsCli::s_table;

// Typical tones (MODEL.md ranges), columns deliberately not in the documented order.
const char* kParams =
    "thickness_um,melanin,blood,eumelanin_ratio,oxygenation\n"
    "100,0.05,0.02,0.7,0.75\n"
    "80,0.15,0.05,0.8,0.7\n"
    "150,0.3,0.01,0.6,0.8\n"
    "60,0.02,0.08,0.5,0.6\n";

TEST_F(MapsCli, ForwardWritesColoursAndSpectra) {
    std::string in = write("p.csv", kParams), out = m_dir.file("f.csv");
    auto r = cli("forward --params-csv " + q(in) + " -o " + q(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream f(out);
    std::string header;
    std::getline(f, header);
    EXPECT_EQ(header, "thickness_um,melanin,blood,eumelanin_ratio,oxygenation,X,Y,Z,L,a,b,r_lin,g_lin,b_lin,clamped");
    CsvTable t = read_output(out);  // also checks every cell is a finite number
    ASSERT_EQ(t.x.size(), 4u);
    EXPECT_EQ(column(t, "melanin")[2], 0.3);  // input echoed
    for (size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(column(t, "clamped")[i], 0) << "row " << i;
        double Y = column(t, "Y")[i];
        EXPECT_GT(Y, 0.01) << "row " << i;
        EXPECT_LT(Y, 1.0) << "row " << i;
        // The columns are one colour: rgb = M * XYZ, Lab of XYZ.
        Eigen::Vector3d xyz(column(t, "X")[i], Y, column(t, "Z")[i]);
        Eigen::Vector3d rgb(column(t, "r_lin")[i], column(t, "g_lin")[i], column(t, "b_lin")[i]);
        EXPECT_LT((xyz_to_linear_srgb(xyz) - rgb).norm(), 1e-6) << "row " << i;
        EXPECT_NEAR(column(t, "L")[i], 116 * std::cbrt(Y) - 16, 1e-5) << "row " << i;
        EXPECT_GT(rgb[0], rgb[2]) << "skin is redder than blue, row " << i;
    }
    // More melanin, darker (rows 0 -> 2).
    EXPECT_LT(column(t, "Y")[2], column(t, "Y")[0]);

    // --spectrum: one R_<nm> per table wavelength, in (0, 1).
    r = cli("forward --spectrum --params-csv " + q(in) + " -o " + q(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    t = read_output(out);
    EXPECT_EQ(t.names.size(), 15u + kWavelengths);
    EXPECT_EQ(t.names[15], "R_380");
    EXPECT_EQ(t.names.back(), "R_1000");
    for (size_t j = 15; j < t.names.size(); ++j)
        for (double v : column(t, t.names[j])) {
            EXPECT_GT(v, 0) << t.names[j];
            EXPECT_LT(v, 1) << t.names[j];
        }
}

TEST_F(MapsCli, ForwardOcclusionScalesTheColourAndOutOfRangeIsClamped) {
    std::string in = write("p.csv",
                           "melanin,eumelanin_ratio,blood,oxygenation,thickness_um,occlusion\n"
                           "0.1,0.7,0.03,0.75,100,1\n"
                           "0.1,0.7,0.03,0.75,100,0.5\n"
                           "2,0.7,0.03,0.75,100,1\n"      // melanin above the range
                           "1,0.7,0.03,0.75,100,1\n");    // its clamped value
    std::string out = m_dir.file("f.csv");
    auto r = cli("forward --spectrum --params-csv " + q(in) + " -o " + q(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    CsvTable t = read_output(out);
    ASSERT_EQ(t.x.size(), 4u);
    constexpr double kPrinted = 1e-8;  // relative rounding of %.9g
    for (const char* c : {"X", "Y", "Z", "r_lin", "g_lin", "b_lin", "R_600", "R_1000"})
        EXPECT_NEAR(column(t, c)[1], 0.5 * column(t, c)[0], kPrinted * column(t, c)[0]) << c;
    EXPECT_LT(column(t, "L")[1], column(t, "L")[0]);
    EXPECT_EQ(column(t, "clamped")[0], 0);
    EXPECT_EQ(column(t, "clamped")[2], 1);
    EXPECT_EQ(column(t, "clamped")[3], 0);
    EXPECT_EQ(column(t, "Y")[2], column(t, "Y")[3]) << "clamped to the axis maximum";
}

// forward -> invert -> forward reproduces the colours. The colours come from the table's own
// forward map, so an exact solution exists and the fit's only error is the convergence of the
// bounded LM (plus the prior's pull along the solution family, weights of 1e-3..1 dE^2 per
// span^2). The bound is the closure p99, 0.3 dE00 (acceptance is median 0.05 on the
// real table), well under the 1 dE00 in_gamut threshold. The re-forward dE00 must also equal the
// reported residual_de00 (same map; only the %.9g / float round trip differs).
TEST_F(MapsCli, InvertThenForwardClosesTheLoop) {
    std::string params = write("p.csv",
                               "melanin,eumelanin_ratio,blood,oxygenation,thickness_um,occlusion\n"
                               "0.05,0.7,0.02,0.75,100,1\n"
                               "0.15,0.8,0.05,0.7,80,1\n"
                               "0.3,0.6,0.01,0.8,150,1\n"
                               "0.02,0.5,0.08,0.6,60,1\n"
                               "0.1,0.74,0.03,0.75,120,0.6\n"
                               "0.2,0.7,0.02,0.75,100,0.8\n");
    std::string fwd = m_dir.file("f.csv");
    auto r = cli("forward --params-csv " + q(params) + " -o " + q(fwd));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    CsvTable f = read_output(fwd);
    const size_t n = f.x.size();
    std::ostringstream rgb;
    rgb.precision(9);
    rgb << "r,g,b\n";
    for (size_t i = 0; i < n; ++i)
        rgb << column(f, "r_lin")[i] << ',' << column(f, "g_lin")[i] << ',' << column(f, "b_lin")[i] << '\n';
    std::string rgb_csv = write("rgb.csv", rgb.str()), inv = m_dir.file("inv.csv");
    r = cli("invert --rgb-csv " + q(rgb_csv) + " -o " + q(inv));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::ifstream h(inv);
    std::string header;
    std::getline(h, header);
    EXPECT_EQ(header,
              "r,g,b,melanin,eumelanin_ratio,blood,oxygenation,thickness_um,occlusion,residual_de00,in_gamut,"
              "uncertainty_melanin,uncertainty_eumelanin_ratio,uncertainty_blood,uncertainty_oxygenation,"
              "uncertainty_thickness_um,uncertainty_occlusion");
    CsvTable p = read_output(inv);
    ASSERT_EQ(p.x.size(), n);

    // Re-forward the fitted parameters with their occlusion.
    std::ostringstream p2;
    p2.precision(17);
    const std::vector<std::string> cols = {"melanin", "eumelanin_ratio", "blood", "oxygenation", "thickness_um",
                                           "occlusion"};
    for (size_t j = 0; j < cols.size(); ++j) p2 << (j ? "," : "") << cols[j];
    p2 << '\n';
    for (size_t i = 0; i < n; ++i)
        for (size_t j = 0; j < cols.size(); ++j) p2 << column(p, cols[j])[i] << (j + 1 < cols.size() ? ',' : '\n');
    std::string refwd = m_dir.file("f2.csv");
    r = cli("forward --params-csv " + q(write("p2.csv", p2.str())) + " -o " + q(refwd));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    CsvTable g = read_output(refwd);
    ASSERT_EQ(g.x.size(), n);
    constexpr double kClosureDe00 = 0.3;
    for (size_t i = 0; i < n; ++i) {
        Eigen::Vector3d a(column(f, "r_lin")[i], column(f, "g_lin")[i], column(f, "b_lin")[i]);
        Eigen::Vector3d b(column(g, "r_lin")[i], column(g, "g_lin")[i], column(g, "b_lin")[i]);
        double de = ciede2000(lab_of_linear_srgb(a), lab_of_linear_srgb(b));
        EXPECT_LT(de, kClosureDe00) << "row " << i << " rgb " << a.transpose() << " -> " << b.transpose();
        EXPECT_NEAR(de, column(p, "residual_de00")[i], 1e-3) << "row " << i;
        EXPECT_EQ(column(p, "in_gamut")[i], 1) << "row " << i;
        EXPECT_EQ(column(g, "clamped")[i], 0) << "the fit stays inside the ranges, row " << i;
        for (const char* u : {"uncertainty_melanin", "uncertainty_occlusion"})
            EXPECT_GE(column(p, u)[i], 0) << u << ", row " << i;
    }
}

TEST_F(MapsCli, InvertFlagsBadColoursWithoutFailing) {
    std::string in = write("rgb.csv",
                           "b,g,r\n"  // any column order
                           "0.2,0.25,0.4\n"
                           "0.1,0.2,-0.1\n"
                           "0,0,0\n"
                           "1,0,0\n"
                           "1e6,1e6,1e6\n");
    std::string out = m_dir.file("inv.csv");
    auto r = cli("invert --rgb-csv " + q(in) + " -o " + q(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    CsvTable t = read_output(out);  // every cell finite
    ASSERT_EQ(t.x.size(), 5u);
    EXPECT_EQ(column(t, "r")[1], -0.1) << "inputs echoed in r,g,b order";
    for (size_t i = 1; i < 5; ++i) EXPECT_EQ(column(t, "in_gamut")[i], 0) << "row " << i;
    for (size_t i = 0; i < 5; ++i) {
        EXPECT_GT(column(t, "occlusion")[i], 0) << "row " << i;
        EXPECT_LE(column(t, "occlusion")[i], 1) << "row " << i;
    }
}

// --unoccluded-prior moves darkening between occlusion and melanin; the colour is matched
// either way, and a value outside [0, 1) is refused.
TEST_F(MapsCli, UnoccludedPriorSplitsDarkeningBetweenOcclusionAndMelanin) {
    const std::string in = write("rgb.csv", "r,g,b\n0.2,0.125,0.1\n0.12,0.075,0.06\n");  // a skin tone, darkened
    CsvTable t[2];
    const char* prior[2] = {"0.05", "0.95"};
    for (int k = 0; k < 2; ++k) {
        const std::string out = m_dir.file(std::string("p") + std::to_string(k) + ".csv");
        auto r = cli("invert --unoccluded-prior " + std::string(prior[k]) + " --rgb-csv " + q(in) + " -o " + q(out));
        ASSERT_EQ(r.exit_code, 0) << r.err;
        t[k] = read_output(out);
    }
    for (size_t i = 0; i < 2; ++i) {
        EXPECT_LT(column(t[0], "occlusion")[i], column(t[1], "occlusion")[i]) << "row " << i;
        EXPECT_GT(column(t[0], "melanin")[i], 0);
        EXPECT_LT(column(t[0], "melanin")[i], column(t[1], "melanin")[i]) << "row " << i;
        for (int k = 0; k < 2; ++k) EXPECT_LT(column(t[k], "residual_de00")[i], 0.3) << "row " << i;
    }
    auto r = cli("invert --unoccluded-prior 1 --rgb-csv " + q(in) + " -o " + q(m_dir.file("bad.csv")));
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("--unoccluded-prior"), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(m_dir.file("bad.csv")));
}

TEST_F(MapsCli, InvertConvertsTheInputColourSpace) {
    // The same colour as linear Rec.709 and as sRGB-encoded texture values.
    Eigen::Vector3d lin(0.4, 0.25, 0.2);
    std::ostringstream enc;
    enc.precision(9);
    enc << "r,g,b\n" << srgb_encode(lin[0]) << ',' << srgb_encode(lin[1]) << ',' << srgb_encode(lin[2]) << '\n';
    std::string a = write("lin.csv", "r,g,b\n0.4,0.25,0.2\n"), b = write("enc.csv", enc.str());
    auto r = cli("invert --rgb-csv " + q(a) + " -o " + q(m_dir.file("a.csv")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = cli("invert --colorspace 'sRGB - Texture' --rgb-csv " + q(b) + " -o " + q(m_dir.file("b.csv")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    CsvTable ta = read_output(m_dir.file("a.csv")), tb = read_output(m_dir.file("b.csv"));
    EXPECT_NEAR(column(tb, "r")[0], srgb_encode(0.4), 1e-8) << "r,g,b echo the input as given";
    // Same colour in -> same fit, up to float conversion (OCIO) and LM convergence.
    for (const char* c : {"melanin", "blood", "occlusion"})
        EXPECT_NEAR(column(ta, c)[0], column(tb, c)[0], 0.02 * column(ta, c)[0]) << c;
}

TEST_F(MapsCli, BadInputsAreClearErrorsAndWriteNothing) {
    std::string out = m_dir.file("out.csv");
    auto r = cli("forward --params-csv " + q(m_dir.file("missing.csv")) + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("missing.csv"), std::string::npos) << r.err;

    std::string nan = write("nan.csv", "r,g,b\n0.1,0.2,0.3\n0.1,nan,0.3\n");
    r = cli("invert --rgb-csv " + q(nan) + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find(nan + ":3:2"), std::string::npos) << r.err;

    std::string word = write("word.csv", std::string(kParams) + "100,0.05,abc,0.7,0.75\n");
    r = cli("forward --params-csv " + q(word) + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find(word + ":6:3"), std::string::npos) << r.err;

    std::string no_blood = write("nb.csv", "melanin,eumelanin_ratio,oxygenation,thickness_um\n0.1,0.7,0.7,100\n");
    r = cli("forward --params-csv " + q(no_blood) + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("no column named 'blood'"), std::string::npos) << r.err;

    std::string occ = write("occ.csv", "melanin,eumelanin_ratio,blood,oxygenation,thickness_um,occlusion\n"
                                       "0.1,0.7,0.03,0.75,100,1.5\n");
    r = cli("forward --params-csv " + q(occ) + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find(occ + ":2:6: occlusion = 1.5 is outside [0, 1]"), std::string::npos) << r.err;

    std::string good = write("p.csv", kParams);
    r = run_cli("forward --table " + q(m_dir.file("none.h5")) + " --params-csv " + q(good) + " -o " + q(out),
                m_dir.path());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("none.h5' does not exist"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("skinspace bake"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << "no output on error";
}

TEST_F(MapsCli, UnknownColourSpaceAndMethodAreClearErrors) {
    std::string in = write("rgb.csv", "r,g,b\n0.4,0.25,0.2\n"), out = m_dir.file("out.csv");
    auto r = cli("invert --colorspace 'Linear Rec.907' --rgb-csv " + q(in) + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 2);  // usage errors: the command line alone is wrong
    EXPECT_NE(r.err.find("'Linear Rec.907'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'Linear Rec.709 (sRGB)'"), std::string::npos) << "lists the valid names: " << r.err;
    EXPECT_NE(r.err.find("'ACEScg'"), std::string::npos) << r.err;
    r = cli("invert --method mlp --rgb-csv " + q(in) + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 1);
    // No weights next to the test table: the error names the file it looked for.
    EXPECT_NE(r.err.find("_mlp.bin: cannot open MLP weights file"), std::string::npos) << r.err;
    r = cli("invert --method hsv --rgb-csv " + q(in) + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("not one of: cache, flann, mlp"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
}

TEST_F(MapsCli, InvertByCacheLoadsTheTablesCache) {
    std::string in = write("rgb.csv", "r,g,b\n0.4,0.25,0.2\n0.3,0.2,0.15\n"), out = m_dir.file("out.csv");
    // A saved cache at the default location <table>.cache is loaded, by CSV runs as by images
    // (one policy, inverse/cache_store.h; when absent, the full cache is built and saved: the
    // image tests and the demo go through that).
    std::string cache = m_dir.file("t.cache");
    auto r = cli("build-cache --resolution 16 -o " + q(cache));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(fs::exists(cache));
    fs::copy_file(cache, s_table + ".cache", fs::copy_options::overwrite_existing);
    for (const char* refine : {"never", "untrusted"}) {
        r = cli(std::string("invert --method cache --refine ") + refine + " --rgb-csv " + q(in) + " -o " + q(out));
        EXPECT_EQ(r.exit_code, 0) << r.err;
        EXPECT_EQ(r.err.find("building it"), std::string::npos) << r.err;
        CsvTable t = read_output(out);
        ASSERT_EQ(t.x.size(), 2u);
        if (std::string(refine) == "untrusted")
            for (double v : column(t, "residual_de00")) EXPECT_LT(v, 1.0);
    }
    fs::remove(s_table + ".cache");
    // (A cache of another table is refused: tests/inverse/rgb_cache_test.cpp.)
    r = cli("invert --method flann --refine never --rgb-csv " + q(in) + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 2);  // usage errors
    EXPECT_NE(r.err.find("--refine applies to --method cache and mlp only"), std::string::npos) << r.err;
    r = cli("invert --method cache --refine sometimes --rgb-csv " + q(in) + " -o " + q(out));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("not one of: never, untrusted, always"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace skinspace
