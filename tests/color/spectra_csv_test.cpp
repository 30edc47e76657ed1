// Tests for src/color/spectra_csv.h and src/color/spectra_color.h: the filling rule and its
// report, the errors (each "file:line:col: ..."), and the measured example files.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>

#include "support/temp_dir.h"
#include "color/spectra_color.h"
#include "color/spectra_csv.h"
#include "core/paths.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;

class SpectraCsv : public ::testing::Test {
protected:
    void SetUp() override {
        const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
        m_dir = fs::temp_directory_path() /
                ("skinspace_spectra_csv_" + std::to_string(stamp) + "_" +
                 std::to_string(std::random_device{}()));
        fs::create_directories(m_dir);
    }
    void TearDown() override { fs::remove_all(m_dir); }

    std::string write(const std::string& name, const std::string& text) {
        const fs::path p = m_dir / name;
        std::ofstream(p) << text;
        return p.string();
    }

    // Expects read_spectra_csv to throw std::runtime_error starting with "path:line:col:" and
    // containing `fragment`.
    void expect_error(const std::string& path, int line, int col, const std::string& fragment) {
        try {
            read_spectra_csv(path);
            FAIL() << "expected std::runtime_error for " << path;
        } catch (const std::runtime_error& e) {
            const std::string what = e.what();
            const std::string where = path + ":" + std::to_string(line) + ":" + std::to_string(col) + ":";
            EXPECT_EQ(what.rfind(where, 0), 0u) << "want prefix " << where << " in: " << what;
            EXPECT_NE(what.find(fragment), std::string::npos) << what;
            EXPECT_EQ(what.find('\n'), std::string::npos) << "message must be one line: " << what;
        }
    }

    fs::path m_dir;
};

TEST_F(SpectraCsv, FillsGapsByInterpolationAndEndsByHold) {
    const std::string path = write("gaps.csv",
                                   "# comment\n"
                                   "wavelength_nm,a,b\n"
                                   "400,,0.5\n"
                                   "500,0.2,\n"
                                   "600,,\n"
                                   "700,0.6,0.7\n"
                                   "800,,0.9\n");
    const MeasuredSpectra s = read_spectra_csv(path);
    ASSERT_EQ(s.size(), 2u);
    EXPECT_EQ(s.values[0], (std::vector<double>{0.2, 0.2, 0.4, 0.6, 0.6}));
    EXPECT_NEAR(s.values[1][1], 0.5 + (0.7 - 0.5) / 3.0, 1e-15);
    EXPECT_NEAR(s.values[1][2], 0.5 + 2.0 * (0.7 - 0.5) / 3.0, 1e-15);
    EXPECT_EQ(s.measured[0], (std::vector<bool>{false, true, false, true, false}));
    ASSERT_EQ(s.notes.size(), 2u);
    EXPECT_EQ(s.notes[0], path + ": spectrum 'a' (column 2): 380-500 nm held at the 500 nm value; "
                                 "600-600 nm interpolated between 500 and 700 nm; 700-780 nm held "
                                 "at the 700 nm value");
    EXPECT_EQ(s.notes[1], path + ": spectrum 'b' (column 3): 380-400 nm held at the 400 nm value; "
                                 "500-600 nm interpolated between 400 and 700 nm");
}

TEST_F(SpectraCsv, NoNotesWhenFullyMeasured) {
    const std::string path = write("full.csv", "wavelength_nm,a\n380,0.1\n780,0.2\n");
    EXPECT_TRUE(read_spectra_csv(path).notes.empty());
}

TEST_F(SpectraCsv, GapOutsideColourRangeIsMarked) {
    const std::string path =
        write("nir.csv", "wavelength_nm,a\n380,0.1\n780,0.2\n900,\n1000,0.5\n");
    const MeasuredSpectra s = read_spectra_csv(path);
    ASSERT_EQ(s.notes.size(), 1u);
    EXPECT_NE(s.notes[0].find("900-900 nm interpolated between 780 and 1000 nm (no effect on colour)"),
              std::string::npos)
        << s.notes[0];
}

TEST_F(SpectraCsv, SpectrumWithoutColourRangeNamesColumnAndRange) {
    const std::string path =
        write("nir_only.csv", "wavelength_nm,ok,nir\n700,0.1,\n790,0.2,0.3\n1000,0.3,0.4\n");
    expect_error(path, 1, 3, "spectrum 'nir' (column 3) has no measured value inside 380-780 nm (measured 790-1000 nm)");
}

TEST_F(SpectraCsv, SpectrumWithOneValueIsAnError) {
    const std::string path = write("one.csv", "wavelength_nm,a,b\n500,0.1,\n600,0.2,0.3\n");
    expect_error(path, 1, 3, "has 1 measured value(s); at least 2");
}

TEST_F(SpectraCsv, ReaderErrorsCarryFileLineColumn) {
    expect_error(write("text.csv", "wavelength_nm,a\n500,0.1\n600,abc\n"), 3, 2, "not a finite number");
    expect_error(write("unsorted.csv", "wavelength_nm,a\n600,0.1\n500,0.2\n"), 3, 1, "does not increase");
    expect_error(write("dup.csv", "wavelength_nm,a\n500,0.1\n500,0.2\n"), 3, 1, "does not increase");
    expect_error(write("empty.csv", ""), 1, 1, "empty file");
    expect_error((m_dir / "missing.csv").string(), 0, 0, "cannot open");
}

TEST_F(SpectraCsv, ComputeColorsOfGreyCard) {
    // A flat 18 % reflector: XYZ = 0.18 * white, L* = 49.4961, linear sRGB = 0.18 under D65.
    constexpr double kTol = 1e-9;
    const std::string path = write("grey.csv", "wavelength_nm,grey\n400,0.18\n700,0.18\n");
    const SpectraColors c = compute_spectra_colors(path, "D65", "2");
    ASSERT_EQ(c.spectra.size(), 1u);
    EXPECT_NEAR(c.spectra[0].xyz.y(), 0.18, kTol);
    EXPECT_NEAR(c.spectra[0].lab.x(), 49.4961076, 1e-6);
    EXPECT_NEAR(c.spectra[0].lab.y(), 0.0, kTol);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(c.spectra[0].linear_srgb[i], 0.18, 1e-6) << i;
    const std::string csv = format_spectra_colors_csv(c);
    EXPECT_EQ(csv.substr(0, csv.find('\n')), "spectrum,X,Y,Z,L,a,b,r_lin,g_lin,b_lin");
    EXPECT_NE(csv.find("\ngrey,0.171077,0.180000,0.195984,49.496108,0.000000,0.000000,0.180000,0.180000,0.180000\n"),
              std::string::npos)
        << csv;
}

TEST(SpectraCsvMeasured, ExampleFilesGivePlausibleSkinColours) {
    const std::string dir = testing::root() + "/../shared/data/measured";
    if (!fs::exists(dir)) GTEST_SKIP() << "measured spectra not found: " << dir;
    for (const char* file : {"iset_hyspex_faces_cheek.csv", "iset_vrhel_skin.csv"}) {
        const SpectraColors c = compute_spectra_colors(dir + "/" + file);
        double y_min = 1, y_max = 0;
        for (const SpectrumColor& s : c.spectra) {
            y_min = std::min(y_min, s.xyz.y());
            y_max = std::max(y_max, s.xyz.y());
            EXPECT_GT(s.lab.y(), 0.0) << file << " " << s.name << ": skin has a* > 0";
            EXPECT_GT(s.lab.z(), 0.0) << file << " " << s.name << ": skin has b* > 0";
        }
        std::printf("[ figure   ] %s: %zu spectra, Y %.4f-%.4f, %zu fill notes\n", file,
                    c.spectra.size(), y_min, y_max, c.notes.size());
        EXPECT_GT(y_min, 0.01) << file;
        EXPECT_LT(y_max, 0.6) << file;
        EXPECT_EQ(c.notes.size(), c.spectra.size()) << file << ": both files miss part of 380-780";
    }
}

}  // namespace
}  // namespace skinspace
