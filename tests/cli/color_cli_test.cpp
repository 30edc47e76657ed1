// Tests for `skinspace color` (tools/skinspace/cmd_color.cpp): runs the real binary
// ($SKINSPACE_CLI) on the measured example files and on bad inputs.
#include <gtest/gtest.h>

#include "support/temp_dir.h"
#include "support/cli.h"

#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/paths.h"

namespace {

namespace fs = std::filesystem;

struct RunResult {
    int exit_code = -1;
    std::string out, err;
};

std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    std::ostringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

std::string cli_path() { return skinspace::testing::cli_path(); }  // support/cli.h

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

class ColorCli : public ::testing::Test {
protected:
    void SetUp() override {
        m_cli = cli_path();
        if (m_cli.empty()) GTEST_SKIP() << "SKINSPACE_CLI not set and no skinspace binary found";
        const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
        m_dir = fs::temp_directory_path() / ("skinspace_color_cli_" + std::to_string(stamp) + "_" +
                                             std::to_string(std::random_device{}()));
        fs::create_directories(m_dir);
    }
    void TearDown() override {
        if (!m_dir.empty()) fs::remove_all(m_dir);
    }

    // Runs `skinspace color ARGS` with stdout and stderr captured into files.
    RunResult run(const std::string& args) {
        const fs::path out = m_dir / "stdout.txt", err = m_dir / "stderr.txt";
        const std::string cmd = "'" + m_cli + "' color " + args + " > '" + out.string() + "' 2> '" +
                                err.string() + "'";
        const int status = std::system(cmd.c_str());
        RunResult r;
        r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        r.out = slurp(out);
        r.err = slurp(err);
        return r;
    }

    std::string write(const std::string& name, const std::string& text) {
        const fs::path p = m_dir / name;
        std::ofstream(p) << text;
        return p.string();
    }

    std::string measured(const std::string& file) {
        return skinspace::testing::root() + "/../shared/data/measured/" + file;
    }

    void expect_bad_input(const std::string& path, const std::string& where) {
        const RunResult r = run("'" + path + "'");
        EXPECT_NE(r.exit_code, 0) << path;
        EXPECT_TRUE(r.out.empty()) << path << " printed to stdout: " << r.out;
        EXPECT_NE(r.err.find("skinspace: error: " + path + ":" + where + ":"), std::string::npos)
            << "want '" << path << ":" << where << ":' in stderr: " << r.err;
    }

    std::string m_cli;
    fs::path m_dir;
};

void check_measured_output(const RunResult& r, size_t n_spectra, const std::string& file) {
    ASSERT_EQ(r.exit_code, 0) << file << ": " << r.err;
    const std::vector<std::string> lines = lines_of(r.out);
    ASSERT_EQ(lines.size(), n_spectra + 1) << file;
    EXPECT_EQ(lines[0], "spectrum,X,Y,Z,L,a,b,r_lin,g_lin,b_lin");
    for (size_t i = 1; i < lines.size(); ++i) {
        std::vector<std::string> cells;
        std::istringstream in(lines[i]);
        for (std::string c; std::getline(in, c, ',');) cells.push_back(c);
        ASSERT_EQ(cells.size(), 10u) << lines[i];
        const double y = std::stod(cells[2]);
        // Skin reflects roughly 3-50 % of D65 luminance (dark to very fair).
        EXPECT_GT(y, 0.03) << lines[i];
        EXPECT_LT(y, 0.5) << lines[i];
    }
    EXPECT_NE(r.err.find("held at the"), std::string::npos) << "fill notes expected: " << r.err;
}

TEST_F(ColorCli, HyspexFileGivesOneRowPerSpectrum) {
    const std::string path = measured("iset_hyspex_faces_cheek.csv");
    if (!fs::exists(path)) GTEST_SKIP() << "measured spectra not found: " << path;
    check_measured_output(run("'" + path + "'"), 69, path);
}

TEST_F(ColorCli, VrhelFileGivesOneRowPerSpectrumWithOptions) {
    const std::string path = measured("iset_vrhel_skin.csv");
    if (!fs::exists(path)) GTEST_SKIP() << "measured spectra not found: " << path;
    check_measured_output(run("'" + path + "' --illuminant D50 --observer 10"), 26, path);
}

TEST_F(ColorCli, PerfectReflectorIsWhite) {
    const RunResult r = run("'" + write("white.csv", "wavelength_nm,white\n380,1\n780,1\n") + "'");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("white,0.950430,1.000000,1.088801,100.000000,0.000000,0.000000,1.000000,1.000000,1.000000"),
              std::string::npos)
        << r.out;
}

TEST_F(ColorCli, BadInputsFailWithFileLineColumnAndEmptyStdout) {
    expect_bad_input((m_dir / "missing.csv").string(), "0:0");
    expect_bad_input(write("text.csv", "wavelength_nm,a\n500,0.1\n600,abc\n"), "3:2");
    expect_bad_input(write("unsorted.csv", "wavelength_nm,a\n600,0.1\n500,0.2\n"), "3:1");
    expect_bad_input(write("dup.csv", "wavelength_nm,a\n500,0.1\n500,0.2\n"), "3:1");
    expect_bad_input(write("nir.csv", "wavelength_nm,a,b\n500,0.1,\n800,0.2,0.3\n900,0.3,0.4\n"), "1:3");
    expect_bad_input(write("empty.csv", ""), "1:1");
}

TEST_F(ColorCli, UnknownIlluminantListsValidNames) {
    const RunResult r = run("'" + write("ok.csv", "wavelength_nm,a\n380,0.5\n780,0.5\n") +
                            "' --illuminant D75");
    EXPECT_NE(r.exit_code, 0);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_NE(r.err.find("LED-V1"), std::string::npos) << r.err;
}

TEST_F(ColorCli, HelpDescribesFillRule) {
    const RunResult r = run("--help");
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_NE(r.out.find("interpolated linearly"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("--observer"), std::string::npos) << r.out;
}

}  // namespace
