// invert IMAGE / reconstruct / edit / demo as a user runs them, on a tiny table baked by the
// CLI: the happy path, OpenEXR's own tools on the output, every bad input of issue 6, Ctrl-C.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include <OpenImageIO/imageio.h>

#include "image/exr_layers.h"
#include "image/map_layers.h"
#include "support/cli.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

std::string q(const std::string& s) { return "'" + s + "'"; }

// Writes a w x h RGB EXR filled with a skin-like ramp (linear), optionally with bad pixels.
void write_rgb_exr(const std::string& path, int w, int h, bool bad_pixels = false) {
    const size_t n = size_t(w) * h;
    std::vector<float> r(n), g(n), b(n);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = size_t(y) * w + x;
            const float t = float(x + y) / float(w + h);
            r[i] = 0.30f + 0.15f * t;
            g[i] = 0.18f + 0.08f * t + 0.001f * float(y % 7);
            b[i] = 0.13f + 0.05f * t + 0.001f * float(x % 5);
        }
    if (bad_pixels) {
        r[0] = NAN;
        g[1] = INFINITY;
        b[2] = -0.1f;
    }
    LayeredExrWriter wr(path, {0, 0, w - 1, h - 1}, {{"R", true}, {"G", true}, {"B", true}});
    wr.write_rows(h, {r.data(), g.data(), b.data()});
    wr.commit();
}

void write_png(const std::string& path, int w, int h, int channels) {
    std::vector<uint8_t> px(size_t(w) * h * channels, 128);
    auto out = OIIO::ImageOutput::create(path);
    OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::UINT8);
    ASSERT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::UINT8, px.data()) && out->close());
}

bool no_leftovers(const std::string& dir) {
    for (const auto& e : fs::directory_iterator(dir))
        if (e.path().filename().string().find(".tmp.") != std::string::npos) return false;
    return true;
}

class ImageCli : public ::testing::Test {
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
        // A small cache beside the table (what `invert --method cache` loads).
        r = run_cli("build-cache --table " + q(s_table) + " --resolution 16", s_dir->path());
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    static void TearDownTestSuite() { s_dir.reset(); }
    testing::CliResult cli(const std::string& args) { return run_cli(args + " --table " + q(s_table), m_dir.path()); }
    // Runs a failing command: exit `exit_code` (1 runtime, 2 usage), one "skinspace: error:" line
    // containing `needle`, no output.
    void expect_clean_failure(const std::string& args, const std::string& output, const std::string& needle,
                              int exit_code = 1) {
        auto r = cli(args);
        EXPECT_EQ(r.exit_code, exit_code) << args << "\n" << r.err;
        EXPECT_NE(r.err.find("skinspace: error:"), std::string::npos) << r.err;
        EXPECT_NE(r.err.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.err;
        EXPECT_FALSE(fs::exists(output)) << args;
        EXPECT_TRUE(no_leftovers(m_dir.path())) << args;
    }
    static std::unique_ptr<testing::TempDir> s_dir;
    static std::string s_table;
    testing::TempDir m_dir;
};
std::unique_ptr<testing::TempDir> ImageCli::s_dir;
std::string ImageCli::s_table;

TEST_F(ImageCli, InvertReconstructEditWriteLayeredExrsThatOpenExrToolsRead) {
    const std::string in = m_dir.file("face.exr"), maps = m_dir.file("maps.exr");
    write_rgb_exr(in, 40, 30);
    auto r = cli("invert " + q(in) + " -o " + q(maps) + " --previews " + q(m_dir.file("prev")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("inverted 1200 of 1200 pixels"), std::string::npos) << r.err;
    EXPECT_TRUE(fs::exists(m_dir.file("prev/params.melanin.png")));
    // exrheader (Debian package openexr) lists the layers of DESIGN.md.
    if (std::system("command -v exrheader > /dev/null") == 0) {
        std::string out = m_dir.file("header.txt");
        ASSERT_EQ(std::system(("exrheader " + q(maps) + " > " + q(out)).c_str()), 0);
        const std::string h = testing::slurp(out);
        for (const char* layer : {"albedo.R", "params.melanin", "params.eumelanin_ratio", "params.blood",
                                  "params.oxygenation", "params.thickness_um", "params.occlusion", "fit.residual_de00",
                                  "fit.in_gamut", "uncertainty.melanin", "chromaticities", "colorSpace",
                                  "skinspace:table_id", "piz"})
            EXPECT_NE(h.find(layer), std::string::npos) << layer << " missing from exrheader:\n" << h;
    } else {
        ADD_FAILURE() << "exrheader not installed (tools/setup.sh installs the openexr package)";
    }
    r = cli("reconstruct " + q(maps) + " -o " + q(m_dir.file("albedo.exr")) + " --bands 850,940 --illuminant A,FL11 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    LayeredExrReader back(m_dir.file("albedo.exr"));
    for (const char* c : {"R", "G", "B", "band_850nm.Y", "band_940nm.Y", "render_A.R", "render_FL11.B"}) EXPECT_TRUE(back.has_channel(c)) << c;
    r = cli("edit " + q(maps) + " -o " + q(m_dir.file("tan.exr")) + " --preset tan --blood +0.01");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(LayeredExrReader(m_dir.file("tan.exr")).attribute(kAttrEdits).find("preset tan"), std::string::npos);
    // sRGB output space through OCIO; PNG input (8-bit -> sRGB - Texture by default).
    write_png(m_dir.file("face.png"), 12, 10, 3);
    r = cli("invert " + q(m_dir.file("face.png")) + " -o " + q(m_dir.file("png_maps.exr")) + " --method flann -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(LayeredExrReader(m_dir.file("png_maps.exr")).attribute(kAttrSourceSpace), "sRGB - Texture");
}

TEST_F(ImageCli, ReportTakesTheSpectraOfAMapsFile) {
    const std::string in = m_dir.file("face.exr"), maps = m_dir.file("face_maps.exr");
    write_rgb_exr(in, 30, 20);
    ASSERT_EQ(cli("invert " + q(in) + " -o " + q(maps) + " -q").exit_code, 0);
    auto r = cli("report gamut --maps " + q(maps) + " -o " + q(m_dir.file("g.html")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("600 spectra from the maps"), std::string::npos) << r.err;
    EXPECT_NE(testing::slurp(m_dir.file("g.json")).find("face_maps (maps)"), std::string::npos);
    // Not a maps file: a clear error before any work.
    expect_clean_failure("report gamut --maps " + q(in) + " -o " + q(m_dir.file("h.html")), m_dir.file("h.html"),
                         "not a skinspace maps file");
}

TEST_F(ImageCli, BadPixelsAreFlaggedAndTheRunSucceeds) {
    const std::string in = m_dir.file("bad.exr"), maps = m_dir.file("maps.exr");
    write_rgb_exr(in, 8, 4, true);
    auto r = cli("invert " + q(in) + " -o " + q(maps));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("2 non-finite, 1 zero or negative"), std::string::npos) << r.err;
}

TEST_F(ImageCli, BadInputsAreOneLineErrorsWithNoPartialOutput) {
    const std::string out = m_dir.file("out.exr");
    const std::string good = m_dir.file("good.exr");
    write_rgb_exr(good, 64, 64);
    // Truncated EXR.
    const std::string cut = m_dir.file("cut.exr");
    fs::copy_file(good, cut);
    fs::resize_file(cut, fs::file_size(good) / 2);
    expect_clean_failure("invert " + q(cut) + " -o " + q(out), out, "cut.exr");
    // Zero-size file.
    const std::string empty = m_dir.file("empty.exr");
    std::ofstream(empty).close();
    expect_clean_failure("invert " + q(empty) + " -o " + q(out), out, "empty.exr");
    // Missing file, single channel, unknown colour space (lists the valid names).
    expect_clean_failure("invert " + q(m_dir.file("nope.png")) + " -o " + q(out), out, "nope.png");
    write_png(m_dir.file("grey.png"), 8, 8, 1);
    expect_clean_failure("invert " + q(m_dir.file("grey.png")) + " -o " + q(out), out, "1 channel");
    expect_clean_failure("invert " + q(good) + " -o " + q(out) + " --colorspace 'Rec.2020 Gamma'", out, "ACEScg", 2);
    // Unwritable output location.
    expect_clean_failure("invert " + q(good) + " -o " + q(m_dir.file("no/dir/out.exr")), m_dir.file("no/dir/out.exr"),
                         "out.exr");
    // Mask of another size (names both sizes).
    write_png(m_dir.file("mask.png"), 10, 10, 1);
    expect_clean_failure("invert " + q(good) + " -o " + q(out) + " --mask " + q(m_dir.file("mask.png")), out, "10 x 10");
    // A maps file that is not one, for reconstruct and edit.
    expect_clean_failure("reconstruct " + q(good) + " -o " + q(out), out, "not a skinspace maps file");
    expect_clean_failure("edit " + q(good) + " -o " + q(out) + " --melanin x2", out, "not a skinspace maps file");
    // Bad edit text and unknown preset.
    const std::string maps = m_dir.file("maps.exr");
    ASSERT_EQ(cli("invert " + q(good) + " -o " + q(maps) + " -q").exit_code, 0);
    expect_clean_failure("edit " + q(maps) + " -o " + q(out) + " --melanin 1.3", out, "x1.3 to multiply", 2);
    expect_clean_failure("edit " + q(maps) + " -o " + q(out) + " --preset sunburn", out, "tan, blush, pallor, deocclude", 2);
    expect_clean_failure("reconstruct " + q(maps) + " -o " + q(out) + " --bands 1200", out, "outside the table");
    expect_clean_failure("reconstruct " + q(maps) + " -o " + q(out) + " --illuminant D99", out, "D99", 2);
}

TEST_F(ImageCli, CtrlCLeavesNoPartialFile) {
    const std::string in = m_dir.file("big.exr"), out = m_dir.file("maps.exr");
    write_rgb_exr(in, 600, 600);
    // FLANN on 360k distinct colours takes seconds on the tiny table: long enough to interrupt.
    const std::string cmd = "exec '" + testing::cli_path() + "' invert " + q(in) + " -o " + q(out) +
                            " --method flann -q --strip-rows 8 --table " + q(s_table);
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
        execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        _exit(127);
    }
    // Wait until the temporary exists (the run is writing), then interrupt.
    bool started = false;
    for (int i = 0; i < 600 && !started; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
        for (const auto& e : fs::directory_iterator(m_dir.path()))
            if (e.path().filename().string().find("maps.exr.tmp.") != std::string::npos) started = true;
    }
    ASSERT_TRUE(started) << "the temporary output never appeared";
    kill(pid, SIGINT);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the run finished before the interrupt; the test needs a larger image";
    EXPECT_EQ(WTERMSIG(status), SIGINT);
    EXPECT_FALSE(fs::exists(out));
    EXPECT_TRUE(no_leftovers(m_dir.path()));
}

TEST_F(ImageCli, DemoPrintsEveryMapErrorAndWritesItsFiles) {
    const std::string dir = m_dir.file("demo");
    auto r = cli("demo --size 48 -q -o " + q(dir));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* s : {"closure dE00", "melanin", "eumelanin_ratio", "blood", "oxygenation", "thickness_um", "occlusion"})
        EXPECT_NE(r.out.find(s), std::string::npos) << s << " missing from:\n" << r.out;
    for (const char* f : {"albedo.exr", "albedo.png", "truth_maps.exr", "maps.exr"}) EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
}

}  // namespace
}  // namespace skinspace
