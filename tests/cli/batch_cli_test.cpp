// Issue 16: UDIM patterns and several inputs in one call of invert / edit / reconstruct, and
// --layout per-map, as a user runs them (the shipped table, --method flann, tiny tiles).
#include <gtest/gtest.h>

#include <filesystem>

#include "image/exr_layers.h"
#include "support/cli.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;
std::string q(const std::string& s) { return "'" + s + "'"; }

void write_tile(const std::string& path, float shade) {
    const int w = 8, h = 6;
    std::vector<float> r(size_t(w) * h, 0.35f * shade), g(r.size(), 0.2f * shade), b(r.size(), 0.15f * shade);
    LayeredExrWriter wr(path, {0, 0, w - 1, h - 1}, {{"R"}, {"G"}, {"B"}});
    wr.write_rows(h, {r.data(), g.data(), b.data()});
    wr.commit();
}

TEST(BatchCli, UdimTilesInvertEditAndReconstructInOneCallEach) {
    testing::TempDir d;
    write_tile(d.file("face.1001.exr"), 1.0f);
    write_tile(d.file("face.1002.exr"), 0.8f);
    auto r = run_cli("invert " + q(d.file("face.<UDIM>.exr")) + " -o " + q(d.file("maps.<UDIM>.exr")) + " --method flann",
                     d.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(d.file("maps.1001.exr")));
    EXPECT_TRUE(fs::exists(d.file("maps.1002.exr")));
    EXPECT_FALSE(fs::exists(d.file("maps.<UDIM>.exr")));
    EXPECT_NE(r.err.find("face.1002.exr -> "), std::string::npos) << "a summary per tile: " << r.err;
    EXPECT_NE(r.err.find("total: 2 files, inverted 96 of 96 pixels"), std::string::npos) << r.err;
    // edit and reconstruct: the same patterns; a folder output gets <stem>_<what>.exr.
    r = run_cli("edit " + q(d.file("maps.<UDIM>.exr")) + " -o " + q(d.file("edited/")) + " --melanin x1.2", d.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(d.file("edited/maps.1002_edited.exr")));
    r = run_cli("reconstruct " + q(d.file("maps.1001.exr")) + " " + q(d.file("maps.1002.exr")) + " -o " +
                    q(d.file("{stem}_albedo.exr")) + " -q",
                d.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_TRUE(fs::exists(d.file("maps.1001_albedo.exr")));
    EXPECT_TRUE(fs::exists(d.file("maps.1002_albedo.exr")));
    // Several inputs and one plain output: refused before anything is written.
    r = run_cli("invert " + q(d.file("face.1001.exr")) + " " + q(d.file("face.1002.exr")) + " -o " + q(d.file("one.exr")),
                d.path());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("{stem}"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d.file("one.exr")));
    r = run_cli("invert " + q(d.file("none.<UDIM>.exr")) + " -o " + q(d.file("m.<UDIM>.exr")), d.path());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("no file matches"), std::string::npos) << r.err;
}

TEST(BatchCli, PerMapLayoutWritesOneSingleChannelFilePerMap) {
    testing::TempDir d;
    write_tile(d.file("face.exr"), 1.0f);
    auto r = run_cli("invert " + q(d.file("face.exr")) + " -o " + q(d.file("maps/")) + " --layout per-map --method flann -q",
                     d.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (const char* f : {"albedo", "melanin", "eumelanin_ratio", "blood", "oxygenation", "thickness_um", "occlusion",
                          "residual_de00", "in_gamut", "uncertainty_melanin"})
        EXPECT_TRUE(fs::exists(d.file(std::string("maps/") + f + ".exr"))) << f;
    LayeredExrReader melanin(d.file("maps/melanin.exr"));
    EXPECT_EQ(melanin.channel_names(), std::vector<std::string>{"Y"});
    EXPECT_FALSE(melanin.attribute("skinspace:table_id").empty());
    LayeredExrReader albedo(d.file("maps/albedo.exr"));
    EXPECT_EQ(albedo.channel_names().size(), 3u);
    EXPECT_TRUE(albedo.has_channel("R"));
    size_t files = 0;
    for (const auto& e : fs::directory_iterator(d.file("maps"))) files += e.path().filename().string()[0] == '.' ? 100 : 1;
    EXPECT_EQ(files, 15u) << "no leftover multi-layer file";
}

}  // namespace
}  // namespace skinspace
