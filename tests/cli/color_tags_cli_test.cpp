// Issue 16 acceptance: an input's own colour tags (EXR chromaticities / colorSpace) decide its
// colour space when --colorspace is not given; the shipped ACES CG config by name; a studio
// config through $OCIO that lacks every hard-coded name works through its roles; the maps file
// carries the albedo as its default R, G, B layer and two-part layer names.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <Eigen/LU>
#include <ImfChannelList.h>
#include <ImfChromaticities.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <OpenImageIO/imageio.h>

#include "color/ocio_convert.h"
#include "image/color_tags.h"
#include "image/exr_layers.h"
#include "image/map_layers.h"
#include "support/cli.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

using testing::run_cli;
std::string q(const std::string& s) { return "'" + s + "'"; }

constexpr int kW = 16, kH = 12;

// Skin-like linear Rec.709 ramp, interleaved RGB.
std::vector<float> skin_ramp() {
    std::vector<float> rgb(3 * size_t(kW) * kH);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const size_t i = size_t(y) * kW + x;
            const float t = float(x + y) / float(kW + kH);
            rgb[3 * i] = 0.28f + 0.2f * t;
            rgb[3 * i + 1] = 0.16f + 0.1f * t + 0.002f * float(y % 5);
            rgb[3 * i + 2] = 0.12f + 0.06f * t + 0.002f * float(x % 3);
        }
    return rgb;
}

// An EXR with R, G, B FLOAT and exactly the tags given (none by default: OpenEXR's Header
// adds no chromaticities or colorSpace of its own).
void write_exr(const std::string& path, const std::vector<float>& rgb, const std::string& color_space,
               const std::optional<Chromaticities>& chroma) {
    Imf::Header h(kW, kH);
    for (const char* c : {"R", "G", "B"}) h.channels().insert(c, Imf::Channel(Imf::FLOAT));
    if (!color_space.empty()) h.insert("colorSpace", Imf::StringAttribute(color_space));
    if (chroma) {
        const auto& c = *chroma;
        Imf::addChromaticities(h, Imf::Chromaticities({float(c[0]), float(c[1])}, {float(c[2]), float(c[3])},
                                                      {float(c[4]), float(c[5])}, {float(c[6]), float(c[7])}));
    }
    Imf::OutputFile out(path.c_str(), h);
    Imf::FrameBuffer fb;
    const size_t xs = 3 * sizeof(float), ys = xs * kW;
    for (int c = 0; c < 3; ++c)
        fb.insert(std::string(1, "RGB"[c]), Imf::Slice(Imf::FLOAT, (char*)(rgb.data() + c), xs, ys));
    out.setFrameBuffer(fb);
    out.writePixels(kH);
}

// A studio-style OCIO v2 config: ACES2065-1 reference under its own names, no linear Rec.709
// space under any name skinspace knows; only the roles say what is what. AP1 -> AP0 matrix:
// ACES TB-2014-004 (same white, no adaptation).
const char* kStudioConfig = R"(ocio_profile_version: 2
roles:
  reference: studio_ap0
  default: studio_ap0
  scene_linear: studio_ap1
  aces_interchange: studio_ap0
  texture_paint: studio_ap1
  color_picking: studio_ap1
  data: studio_data
file_rules:
  - !<Rule> {name: Default, colorspace: default}
displays:
  studio_display:
    - !<View> {name: Raw, colorspace: studio_data}
active_displays: []
active_views: []
colorspaces:
  - !<ColorSpace>
    name: studio_ap0
    isdata: false
  - !<ColorSpace>
    name: studio_ap1
    isdata: false
    to_scene_reference: !<MatrixTransform> {matrix: [0.6954522414, 0.1406786965, 0.1638690622, 0, 0.0447945634, 0.8596711185, 0.0955343182, 0, -0.0055258826, 0.0040252103, 1.0015006723, 0, 0, 0, 0, 1]}
  - !<ColorSpace>
    name: studio_data
    isdata: true
)";

std::vector<std::vector<float>> read_params(const std::string& maps) {
    LayeredExrReader in(maps);
    std::vector<std::vector<float>> out;
    for (const char* name : kParamLayers) {
        std::vector<float> v(size_t(in.width()) * in.height());
        in.read_rows(0, in.height(), {name}, {v.data()});
        out.push_back(v);
    }
    return out;
}

// Median over pixels and parameters of |a - b| / |b|.
double median_relative_difference(const std::string& a_maps, const std::string& b_maps) {
    const auto a = read_params(a_maps), b = read_params(b_maps);
    std::vector<double> rel;
    for (size_t d = 0; d < a.size(); ++d)
        for (size_t i = 0; i < a[d].size(); ++i)
            rel.push_back(std::abs(double(a[d][i]) - b[d][i]) / std::max(1e-6, std::abs(double(b[d][i]))));
    std::nth_element(rel.begin(), rel.begin() + long(rel.size() / 2), rel.end());
    return rel[rel.size() / 2];
}

class ColorTagsCli : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        s_dir = std::make_unique<testing::TempDir>();
        // The shipped table: loading it is faster than baking a tiny one in every test process.
        s_table = testing::root() + "/lut/default.h5";
        // The Rec.709 original and its ACEScg twin (the same scene values, converted by OCIO).
        const std::vector<float> rec709 = skin_ramp();
        std::vector<float> acescg = rec709;
        ColorSpaceConverter().convert_rgb(acescg.data(), acescg.size() / 3, "Linear Rec.709 (sRGB)", "ACEScg");
        write_exr(s_dir->file("rec709.exr"), rec709, "", std::nullopt);
        write_exr(s_dir->file("acescg_tagged.exr"), acescg, "ACEScg", kAcesAp1Chromaticities);
        write_exr(s_dir->file("acescg_chroma.exr"), acescg, "", kAcesAp1Chromaticities);
        write_exr(s_dir->file("acescg_untagged.exr"), acescg, "", std::nullopt);
        write_exr(s_dir->file("unknown_tag.exr"), acescg, "Studio Log 7", std::nullopt);
        auto r = run_cli("invert " + q(s_dir->file("rec709.exr")) + " -o " + q(s_dir->file("rec709_maps.exr")) +
                        " --method flann --float -q --table " + q(s_table),
                    s_dir->path());
        ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    static void TearDownTestSuite() { s_dir.reset(); }
    // Inverts `input` with `args` (and environment assignments `env`); returns the params'
    // median relative difference to the Rec.709 original's maps (1e9 when the run fails).
    double invert_and_compare(const std::string& input, const std::string& args, const std::string& env = "") {
        const std::string maps = m_dir.file("maps" + std::to_string(++m_runs) + ".exr");
        const std::string cmd = env + " '" + testing::cli_path() + "' invert " + q(s_dir->file(input)) + " -o " + q(maps) +
                                " --method flann --float --table " + q(s_table) + " " + args + " > " +
                                q(m_dir.file("out")) + " 2> " + q(m_dir.file("err"));
        const int status = std::system(cmd.c_str());
        m_err = testing::slurp(m_dir.file("err"));
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd << "\n" << m_err;
        if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) return 1e9;
        const double d = median_relative_difference(maps, s_dir->file("rec709_maps.exr"));
        std::printf("[ figure ] %s %s: params median relative difference to the Rec.709 twin %.3g\n", input.c_str(),
                    args.c_str(), d);
        return d;
    }
    static std::unique_ptr<testing::TempDir> s_dir;
    static std::string s_table;
    testing::TempDir m_dir;
    std::string m_err;
    int m_runs = 0;
};
std::unique_ptr<testing::TempDir> ColorTagsCli::s_dir;
std::string ColorTagsCli::s_table;

constexpr double kSameMaps = 1e-3;  // issue 16: params relative difference, median

TEST_F(ColorTagsCli, AcesCgTaggedExrGivesTheMapsOfItsRec709TwinWithoutColorspace) {
    EXPECT_LE(invert_and_compare("acescg_tagged.exr", ""), kSameMaps) << m_err;
    EXPECT_NE(m_err.find("ACEScg"), std::string::npos) << "the summary names the space found: " << m_err;
    // Chromaticities alone (no colorSpace attribute): the Bradford matrix path.
    EXPECT_LE(invert_and_compare("acescg_chroma.exr", ""), kSameMaps) << m_err;
    EXPECT_NE(m_err.find("chromaticities"), std::string::npos) << m_err;
}

TEST_F(ColorTagsCli, TheShippedAcesConfigByNameGivesTheSameMaps) {
    EXPECT_LE(invert_and_compare("acescg_tagged.exr", "--ocio-config aces-cg"), kSameMaps) << m_err;
    // ACES names work; an untagged EXR is the config's scene_linear (ACEScg in the ACES config).
    EXPECT_LE(invert_and_compare("acescg_untagged.exr", "--ocio-config aces-cg --colorspace 'ACES - ACEScg'"), kSameMaps);
    EXPECT_LE(invert_and_compare("acescg_untagged.exr", "--ocio-config aces-cg"), kSameMaps) << m_err;
    EXPECT_LE(invert_and_compare("rec709.exr", "--ocio-config aces-cg --colorspace 'Utility - Linear - sRGB'"), kSameMaps);
}

TEST_F(ColorTagsCli, AStudioConfigWithoutTheHardCodedNamesWorksThroughItsRoles) {
    const std::string cfg = m_dir.file("studio.ocio");
    std::ofstream(cfg) << kStudioConfig;
    EXPECT_LE(invert_and_compare("acescg_untagged.exr", "", "OCIO=" + q(cfg)), kSameMaps) << m_err;
    EXPECT_NE(m_err.find("studio_ap1"), std::string::npos) << "default = role scene_linear: " << m_err;
    EXPECT_LE(invert_and_compare("acescg_untagged.exr", "--colorspace studio_ap1", "OCIO=" + q(cfg)), kSameMaps);
}

TEST_F(ColorTagsCli, AnUnknownTagIsRefusedWithTheValidNamesAndAConflictIsAWarningNamingBoth) {
    auto r = run_cli("invert " + q(s_dir->file("unknown_tag.exr")) + " -o " + q(m_dir.file("m.exr")) +
                         " --method flann -q --table " + q(s_table),
                     m_dir.path());
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("'Studio Log 7'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'ACEScg'"), std::string::npos) << "lists the valid names: " << r.err;
    EXPECT_NE(r.err.find("--colorspace"), std::string::npos) << r.err;
    // --colorspace overrides the tag, with a warning that names both.
    EXPECT_LE(invert_and_compare("acescg_tagged.exr", "--colorspace 'Linear Rec.709 (sRGB)'"), 1e9);
    EXPECT_NE(m_err.find("ACEScg"), std::string::npos) << m_err;
    EXPECT_NE(m_err.find("Linear Rec.709 (sRGB)"), std::string::npos) << m_err;
    EXPECT_NE(m_err.find("warning"), std::string::npos) << m_err;
}

TEST_F(ColorTagsCli, MapsWrittenInAcesCgCarryTheirTagsAndInvertBackToTheSameMaps) {
    // invert --output-colorspace ACEScg: the albedo (default R, G, B and albedo.*) in ACEScg,
    // chromaticities AP1; inverting that maps file again reads its tags and gives the same maps.
    const std::string aces_maps = m_dir.file("aces_maps.exr");
    auto r = run_cli("invert " + q(s_dir->file("rec709.exr")) + " -o " + q(aces_maps) +
                         " --output-colorspace ACEScg --method flann -q --table " + q(s_table),
                     m_dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(LayeredExrReader(aces_maps).attribute("colorSpace"), "ACEScg");
    const ColorTag tag = read_color_tag(aces_maps);
    ASSERT_TRUE(tag.chromaticities.has_value());
    EXPECT_TRUE(same_chromaticities(*tag.chromaticities, kAcesAp1Chromaticities));
    std::filesystem::copy_file(aces_maps, s_dir->file("aces_maps_copy.exr"),
                               std::filesystem::copy_options::overwrite_existing);
    EXPECT_LE(invert_and_compare("aces_maps_copy.exr", ""), kSameMaps) << m_err;
}

TEST(ColorTags, ChromaticitiesMatrixMatchesTheShippedConfigsBradfordMatrix) {
    // Linear sRGB (1,0,0) -> ACEScg is (0.613097, 0.070194, 0.020616) in config/ocio/config.ocio.
    const Eigen::Matrix3d to_working = chromaticities_to_working_matrix(kAcesAp1Chromaticities);
    const Eigen::Vector3d red = to_working.inverse() * Eigen::Vector3d(1, 0, 0);
    EXPECT_NEAR(red[0], 0.613097, 2e-6);
    EXPECT_NEAR(red[1], 0.070194, 2e-6);
    EXPECT_NEAR(red[2], 0.020616, 2e-6);
    EXPECT_TRUE(chromaticities_to_working_matrix(kRec709Chromaticities).isIdentity(1e-12));
}

}  // namespace
}  // namespace skinspace
