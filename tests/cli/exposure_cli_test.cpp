// `invert --exposure` as a user runs it (issue 13): a fixed gain and auto on an image and on a
// CSV, the gain recorded as skinspace:exposure with the albedo = input x gain, the warning with
// its suggested gain, and the bad inputs: 0, negative, NaN, text, an empty mask, an all-black or
// all-white image.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "image/exr_layers.h"
#include "image/map_layers.h"
#include "support/cli.h"
#include "support/safety.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

using testing::run_cli;

std::string q(const std::string& s) { return "'" + s + "'"; }

// A skin-like ramp (linear Rec.709), every value times `scale`; or one constant colour.
void write_skin_exr(const std::string& path, int w, int h, float scale, const float* constant = nullptr) {
    const size_t n = size_t(w) * size_t(h);
    std::vector<float> r(n), g(n), b(n);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t i = size_t(y) * size_t(w) + size_t(x);
            const float t = float(x + y) / float(w + h);
            r[i] = constant ? constant[0] : scale * (0.30f + 0.15f * t);
            g[i] = constant ? constant[1] : scale * (0.18f + 0.08f * t);
            b[i] = constant ? constant[2] : scale * (0.13f + 0.05f * t);
        }
    LayeredExrWriter wr(path, {0, 0, w - 1, h - 1}, {{"R", false}, {"G", false}, {"B", false}});
    wr.write_rows(h, {r.data(), g.data(), b.data()});
    wr.commit();
}

class ExposureCli : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        s_dir = std::make_unique<testing::TempDir>();
        s_table = testing::bake_tiny_table(*s_dir);  // with its coarse cache
        ASSERT_FALSE(s_table.empty());
    }
    static void TearDownTestSuite() { s_dir.reset(); }
    static std::string table() { return " --table " + q(s_table); }
    static inline std::unique_ptr<testing::TempDir> s_dir;
    static inline std::string s_table;
};

TEST_F(ExposureCli, FixedGainIsAppliedAndRecorded) {
    testing::TempDir d;
    const std::string in = d.file("face.exr"), out = d.file("maps.exr");
    write_skin_exr(in, 8, 6, 1.0f);
    const auto r = run_cli("invert " + q(in) + " -o " + q(out) + table() + " --exposure 0.8 -q", d.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    LayeredExrReader maps(out);
    ASSERT_TRUE(maps.float_attribute(kAttrExposure).has_value());
    EXPECT_FLOAT_EQ(*maps.float_attribute(kAttrExposure), 0.8f);
    // The albedo layers hold the calibrated input: 0.8 x the file's colours.
    LayeredExrReader src(in);
    std::vector<float> a(48), s(48);
    maps.read_rows(0, 6, {kAlbedoLayers[0]}, {a.data()});
    src.read_rows(0, 6, {"R"}, {s.data()});
    for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], 0.8f * s[i], 1e-6f * s[i]) << i;
    // Without the option: gain 1, recorded all the same.
    const auto r1 = run_cli("invert " + q(in) + " -o " + q(d.file("one.exr")) + table() + " -q", d.path());
    ASSERT_EQ(r1.exit_code, 0) << r1.err;
    EXPECT_FLOAT_EQ(LayeredExrReader(d.file("one.exr")).float_attribute(kAttrExposure).value_or(-1), 1.0f);
}

// An image twice as bright as skin: out of gamut without a gain (with the warning and its
// suggestion); with auto, the gain brings it back inside and is printed and recorded.
TEST_F(ExposureCli, AutoBringsAnOverexposedImageInside) {
    testing::TempDir d;
    const std::string in = d.file("bright.exr"), plain = d.file("plain.exr"), fixed = d.file("auto.exr");
    write_skin_exr(in, 16, 12, 2.2f);
    auto r = run_cli("invert " + q(in) + " -o " + q(plain) + table(), d.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("warning: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("try --exposure auto (estimated gain"), std::string::npos) << r.err;
    r = run_cli("invert " + q(in) + " -o " + q(fixed) + table() + " --exposure auto", d.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("exposure: gain "), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("try --exposure auto"), std::string::npos) << "no warning once corrected: " << r.err;
    LayeredExrReader maps(fixed);
    const float gain = maps.float_attribute(kAttrExposure).value_or(-1);
    EXPECT_GT(gain, 0.2f);
    EXPECT_LT(gain, 0.9f);
    std::vector<float> in_gamut(16 * 12);
    maps.read_rows(0, 12, {kInGamutLayer}, {in_gamut.data()});
    size_t inside = 0;
    for (float v : in_gamut) inside += v > 0.5f ? 1 : 0;
    // The rule puts 99.5 % of the reachable skin inside by the ceiling; the inverse's own flag
    // may disagree within the lattice's resolution on a few pixels of the 192.
    EXPECT_GE(inside, in_gamut.size() * 9 / 10);
}

TEST_F(ExposureCli, CsvTakesTheSameOption) {
    testing::TempDir d;
    const std::string in = d.file("c.csv"), out = d.file("p.csv");
    std::ofstream(in) << "r,g,b\n0.66,0.40,0.29\n0.70,0.42,0.30\n0.62,0.38,0.27\n";
    auto r = run_cli("invert --rgb-csv " + q(in) + " -o " + q(out) + table() + " --exposure auto", d.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("exposure: gain "), std::string::npos) << r.err;
    const std::string text = testing::slurp(out);
    EXPECT_EQ(text.rfind("# skinspace:exposure ", 0), 0u) << text;
    // And the CSV goes straight into forward (its b no longer clashes with CIELAB b).
    r = run_cli("forward --params-csv " + q(out) + " -o " + q(d.file("f.csv")) + table(), d.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(testing::slurp(d.file("f.csv")).find("input_b"), std::string::npos);
}

TEST_F(ExposureCli, BadGainsAndEmptyMasksAreOneLineErrors) {
    testing::TempDir d;
    const std::string in = d.file("face.exr");
    write_skin_exr(in, 4, 4, 1.0f);
    for (const std::string bad : {"0", "-0.5", "nan", "bright", "inf"}) {
        const auto r = run_cli("invert " + q(in) + " -o " + q(d.file("m.exr")) + table() + " --exposure " + bad, d.path());
        EXPECT_NE(r.exit_code, 0) << bad;
        EXPECT_EQ(r.err.rfind("skinspace: error: --exposure '" + bad + "'", 0), 0u) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(std::filesystem::exists(d.file("m.exr"))) << bad;
    }
    // A mask that selects no pixel: nothing to invert is a mistake, said clearly.
    const std::string mask = d.file("mask.exr");
    const float black[3] = {0, 0, 0};
    write_skin_exr(mask, 4, 4, 1.0f, black);
    const auto r = run_cli("invert " + q(in) + " --mask " + q(mask) + " -o " + q(d.file("m.exr")) + table(), d.path());
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("selects no pixel"), std::string::npos) << r.err;
}

// All black or all white: nothing the model makes at any gain. The run completes, every pixel is
// flagged, and the gain is reported as undefined (1 applied).
TEST_F(ExposureCli, BlackOrWhiteImageFlagsPixelsAndLeavesTheGainUndefined) {
    for (float v : {0.0f, 1.0f}) {
        testing::TempDir d;
        const std::string in = d.file("flat.exr"), out = d.file("m.exr");
        const float c[3] = {v, v, v};
        write_skin_exr(in, 6, 4, 1.0f, c);
        const auto r = run_cli("invert " + q(in) + " -o " + q(out) + table() + " --exposure auto", d.path());
        ASSERT_EQ(r.exit_code, 0) << r.err;
        EXPECT_NE(r.err.find("the gain is undefined"), std::string::npos) << r.err;
        LayeredExrReader maps(out);
        EXPECT_FLOAT_EQ(maps.float_attribute(kAttrExposure).value_or(-1), 1.0f);
        std::vector<float> g(24);
        maps.read_rows(0, 4, {kInGamutLayer}, {g.data()});
        for (float x : g) EXPECT_EQ(x, 0.0f) << "value " << v;
    }
}

}  // namespace
}  // namespace skinspace
