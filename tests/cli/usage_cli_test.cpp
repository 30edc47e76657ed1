// Issue 16: every usage error is one "skinspace: error:" line with exit 2; typos get a
// suggestion; `help`, `--version`; a maps file opens in any EXR reader (default R, G, B; two-part
// layer names, grouped as layers by OpenImageIO).
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include "image/exr_layers.h"
#include "support/cli.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

using testing::run_cli;
std::string q(const std::string& s) { return "'" + s + "'"; }

size_t lines(const std::string& s) { return size_t(std::count(s.begin(), s.end(), '\n')); }

TEST(UsageCli, EveryUsageErrorIsOneLineWithExitTwo) {
    testing::TempDir d;
    const std::string img = d.file("in.exr");
    const std::vector<std::string> matrix = {
        "",                                                 // no command
        "invrt",                                            // unknown command
        "--bogus",                                          // unknown global flag
        "invert",                                           // missing -o
        "invert " + q(img) + " --colrspace x -o o.exr",     // unknown flag
        "invert " + q(img) + " -o o.exr --zip-level 12",    // out of range
        "invert " + q(img) + " -o o.exr --strip-rows abc",  // not a number
        "invert " + q(img) + " -o",                         // missing value
        "reconstruct -o a.exr",                             // missing positional
        "edit m.exr",                                       // missing -o
        "info a.h5 b.h5",                                   // extra positional
        "bake --shard",                                     // missing value
        "report",                                           // missing kind
        "help nope",                                        // help for an unknown command
        // Bad values and combinations that the commands find after parsing (issue 16): usage
        // errors too, before any file is read (the inputs here do not exist).
        "invert " + q(img) + " -o o.exr --exposure -0.5",   // out of range
        "invert " + q(img) + " -o o.exr --refine bogus",    // not a choice
        "invert " + q(img) + " -o o.exr --method nope",
        "invert " + q(img) + " -o o.exr --colorspace NotASpace",
        "invert " + q(img) + " -o o.exr --mlp w.bin",       // applies to --method mlp only
        "invert " + q(img) + " -o o.exr --unoccluded-prior nan",
        "invert --rgb-csv c.csv -o o.csv --mask m.png",     // applies to images only
        "forward --params-csv p.csv -o o.csv --method nope",
        "color s.csv --illuminant D66",
        "reconstruct m.exr -o a.exr --bands 900:800:10",
        "edit m.exr -o e.exr --melanin y2",
        "edit m.exr -o e.exr",                              // no edit
        "simulate --melanin 5 --eumelanin-ratio 0.5 --blood 0.1 --oxygenation 0.5 --thickness-um 100",
        "bake --shard 4/2 -o t.h5",
        "build-cache --resolution 2",
        "train-mlp --samples 1",
        "calibrate --spectra s.csv -o c.toml --folds 1",
    };
    for (const std::string& args : matrix) {
        const auto r = run_cli(args, d.path());
        EXPECT_EQ(r.exit_code, 2) << "skinspace " << args << "\n" << r.err;
        EXPECT_EQ(lines(r.err), 1u) << "skinspace " << args << "\n" << r.err;
        EXPECT_EQ(r.err.rfind("skinspace: error: ", 0), 0u) << "skinspace " << args << "\n" << r.err;
        EXPECT_TRUE(r.out.empty()) << "skinspace " << args << "\n" << r.out;
    }
}

TEST(UsageCli, TypodCommandsAndFlagsGetASuggestion) {
    testing::TempDir d;
    auto r = run_cli("invrt face.exr -o m.exr", d.path());
    EXPECT_NE(r.err.find("did you mean 'invert'?"), std::string::npos) << r.err;
    r = run_cli("recontruct m.exr -o a.exr", d.path());
    EXPECT_NE(r.err.find("did you mean 'reconstruct'?"), std::string::npos) << r.err;
    r = run_cli("invert face.exr -o m.exr --colrspace ACEScg", d.path());
    EXPECT_NE(r.err.find("did you mean '--colorspace'?"), std::string::npos) << r.err;
    r = run_cli("edit m.exr -o e.exr --melanim x1.2", d.path());
    EXPECT_NE(r.err.find("did you mean '--melanin'?"), std::string::npos) << r.err;
    r = run_cli("help invet", d.path());
    EXPECT_NE(r.err.find("did you mean 'invert'?"), std::string::npos) << r.err;
    // Nothing close: no suggestion, still one line.
    r = run_cli("frobnicate", d.path());
    EXPECT_EQ(r.err.find("did you mean"), std::string::npos) << r.err;
    EXPECT_EQ(r.exit_code, 2);
}

TEST(UsageCli, HelpVersionAndRuntimeErrors) {
    testing::TempDir d;
    auto r = run_cli("help", d.path());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("reconstruct"), std::string::npos);
    EXPECT_NE(r.out.find("Exit status"), std::string::npos) << "documented in --help";
    r = run_cli("help invert", d.path());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("--colorspace"), std::string::npos);
    r = run_cli("--version", d.path());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    for (const char* s : {"skinspace ", "table: ", "OpenColorIO ", "OpenEXR ", "OpenImageIO ", "HDF5 "})
        EXPECT_NE(r.out.find(s), std::string::npos) << s << " in " << r.out;
    // A runtime error: exit 1, one line; a missing table has no size of 2^64 - 1.
    r = run_cli("info " + q(d.file("missing.h5")), d.path());
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_EQ(lines(r.err), 1u) << r.err;
    EXPECT_EQ((r.out + r.err).find("18446744073709551615"), std::string::npos) << r.out << r.err;
    EXPECT_NE(r.err.find("does not exist"), std::string::npos) << r.err;
}

// tools/completion/skinspace.bash offers every command and every long option of each.
TEST(UsageCli, BashCompletionKnowsEveryCommandAndOption) {
    testing::TempDir d;
    const std::string completion = testing::slurp(testing::root() + "/tools/completion/skinspace.bash");
    ASSERT_FALSE(completion.empty());
    const auto top = run_cli("help", d.path());
    for (const char* c : {"color", "absorption", "simulate", "bake", "merge", "info", "forward", "invert", "build-cache",
                          "reconstruct", "edit", "demo", "report", "train-mlp"}) {
        EXPECT_NE(top.out.find(c), std::string::npos) << c;
        const auto h = run_cli(std::string("help ") + c, d.path());
        ASSERT_EQ(h.exit_code, 0) << c;
        const std::string block_start = std::string("        ") + c + ") opts=\"";
        const size_t at = completion.find(block_start);
        ASSERT_NE(at, std::string::npos) << "no completion block for " << c;
        const std::string line = completion.substr(at, completion.find('\n', at) - at);
        const std::string block = line.substr(0, line.rfind('"')) + " ";
        std::istringstream lines(h.out);
        for (std::string line; std::getline(lines, line);) {
            const size_t dash = line.find("--");
            if (line.rfind("  ", 0) != 0 || dash == std::string::npos || line.find_first_not_of(" -,a-zA-Z") < dash) continue;
            std::string opt = line.substr(dash, line.find_first_of(" =,", dash) - dash);
            if (opt == "--help") continue;
            EXPECT_NE(block.find(opt + " "), std::string::npos) << c << " " << opt << " missing from skinspace.bash";
        }
    }
}

// A maps file as other tools see it: OpenImageIO's channel grouping (the layer = the name
// before the last '.', as Nuke splits channels) and the default R, G, B (what OpenCV reads).
TEST(UsageCli, MapsFileHasTheAlbedoAsDefaultRgbAndTwoPartLayerNames) {
    testing::TempDir d;
    const int w = 8, h = 6;
    std::vector<float> r(size_t(w) * h, 0.35f), g(r.size(), 0.2f), b(r.size(), 0.15f);
    {
        LayeredExrWriter wr(d.file("face.exr"), {0, 0, w - 1, h - 1}, {{"R"}, {"G"}, {"B"}});
        wr.write_rows(h, {r.data(), g.data(), b.data()});
        wr.commit();
    }
    const std::string maps = d.file("maps.exr");
    auto res = run_cli("invert " + q(d.file("face.exr")) + " -o " + q(maps) + " --method flann -q", d.path());
    ASSERT_EQ(res.exit_code, 0) << res.err;
    auto in = OIIO::ImageInput::open(maps);
    ASSERT_TRUE(in) << OIIO::geterror();
    const OIIO::ImageSpec spec = in->spec();
    ASSERT_GE(spec.nchannels, 3);
    // OIIO puts the default R, G, B first: channels 0-2 are what cv2.imread / a viewer shows.
    EXPECT_EQ(spec.channelnames[0], "R");
    EXPECT_EQ(spec.channelnames[1], "G");
    EXPECT_EQ(spec.channelnames[2], "B");
    std::vector<float> px(size_t(w) * h * 3);
    ASSERT_TRUE(in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, px.data()));
    EXPECT_NEAR(px[0], 0.35f, 1e-6);
    EXPECT_NEAR(px[2], 0.15f, 1e-6);
    std::map<std::string, std::set<std::string>> layers;
    for (const std::string& c : spec.channelnames) {
        const auto dot = c.find('.');
        if (dot == std::string::npos) {
            layers[""].insert(c);
            continue;
        }
        EXPECT_EQ(c.find('.', dot + 1), std::string::npos) << "three-part name " << c;
        layers[c.substr(0, dot)].insert(c.substr(dot + 1));
    }
    EXPECT_EQ(layers[""], (std::set<std::string>{"R", "G", "B"}));
    EXPECT_EQ(layers["albedo"], (std::set<std::string>{"R", "G", "B"}));
    EXPECT_EQ(layers["params"].count("melanin"), 1u);
    EXPECT_EQ(layers["fit"].count("residual_de00"), 1u);
    // Bands and renders of reconstruct: two-part names that do not clash with A (alpha).
    res = run_cli("reconstruct " + q(maps) + " -o " + q(d.file("albedo.exr")) + " --bands 850 --illuminant A -q",
                  d.path());
    ASSERT_EQ(res.exit_code, 0) << res.err;
    LayeredExrReader back(d.file("albedo.exr"));
    for (const char* c : {"R", "G", "B", "band_850nm.Y", "render_A.R", "render_A.G", "render_A.B"})
        EXPECT_TRUE(back.has_channel(c)) << c;
    EXPECT_FALSE(back.has_channel("A.R"));
}

}  // namespace
}  // namespace skinspace
