// Tests for config/ocio/config.ocio and src/color/ocio_convert.h: ociocheck passes, reference
// values (sRGB curve, Bradford-adapted ACEScg, ACEScct), round trips through every space, RGBA,
// and the error for an unknown space.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "color/ocio_convert.h"
#include "color/srgb.h"
#include "core/paths.h"

namespace skinspace {
namespace {

constexpr const char* kLinear = "Linear Rec.709 (sRGB)";

TEST(OcioConfig, OciocheckPasses) {
    if (std::system("command -v ociocheck > /dev/null 2>&1") != 0)
        GTEST_SKIP() << "ociocheck not installed";
    const std::string cmd = "ociocheck --iconfig '" + default_ocio_config_path() + "' > /dev/null 2>&1";
    EXPECT_EQ(std::system(cmd.c_str()), 0) << "failed: " << cmd;
}

TEST(OcioConfig, HasTheRequiredSpaces) {
    const ColorSpaceConverter conv;
    for (const char* name : {kLinear, "sRGB - Texture", "ACEScg", "ACES2065-1", "CIE XYZ-D65",
                             "Display P3", "ACEScct", "Raw"})
        EXPECT_TRUE(conv.has_color_space(name)) << name;
    EXPECT_EQ(conv.canonical_name("scene_linear"), kLinear);
    EXPECT_EQ(conv.canonical_name("texture_paint"), "sRGB - Texture");
}

TEST(ColorSpaceConverter, SrgbTextureHalfIsLinear0214041) {
    constexpr double kTol = 1e-5;
    const ColorSpaceConverter conv;
    float rgb[3] = {0.5f, 0.5f, 0.5f};
    conv.convert_rgb(rgb, 1, "sRGB - Texture", kLinear);
    for (float v : rgb) EXPECT_NEAR(v, 0.214041, kTol);
}

TEST(ColorSpaceConverter, LinearRedToAcescgIsBradfordAdapted) {
    // The value of the ACES / OCIO reference configs (Bradford CAT D65 -> ACES white).
    constexpr double kTol = 1e-5;
    const ColorSpaceConverter conv;
    float rgb[3] = {1.0f, 0.0f, 0.0f};
    conv.convert_rgb(rgb, 1, kLinear, "ACEScg");
    EXPECT_NEAR(rgb[0], 0.613097, kTol);
    EXPECT_NEAR(rgb[1], 0.070194, kTol);
    EXPECT_NEAR(rgb[2], 0.020616, kTol);
}

TEST(ColorSpaceConverter, AcescctMidGrey) {
    // ACES S-2016-001: ACEScct(0.18) = (log2(0.18) + 9.72) / 17.52 = 0.4135884.
    constexpr double kTol = 1e-5;
    const ColorSpaceConverter conv;
    float rgb[3] = {0.18f, 0.18f, 0.18f};
    conv.convert_rgb(rgb, 1, "ACEScg", "ACEScct");
    for (float v : rgb) EXPECT_NEAR(v, 0.4135884, kTol);
}

TEST(ColorSpaceConverter, XyzSpaceMatchesChromaticityWhiteMatrix) {
    // OCIO's CIE XYZ-D65 uses the chromaticity-defined white (see config.ocio and srgb.h).
    constexpr double kTol = 1e-6;
    const Eigen::Vector3d white(0.9504559270516716, 1.0, 1.0890577507598784);
    const Eigen::Matrix3d m = rgb_to_xyz_matrix({0.64, 0.33}, {0.30, 0.60}, {0.15, 0.06}, white);
    const ColorSpaceConverter conv;
    float rgb[3] = {0.2f, 0.5f, 0.8f};
    conv.convert_rgb(rgb, 1, kLinear, "CIE XYZ-D65");
    const Eigen::Vector3d expect = m * Eigen::Vector3d(0.2, 0.5, 0.8);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(rgb[i], expect[i], kTol) << i;
}

TEST(ColorSpaceConverter, RoundTripsThroughEverySpace) {
    constexpr double kTol = 2e-5;
    const ColorSpaceConverter conv;
    const std::vector<float> original = {0.0f, 0.0f, 0.0f, 0.18f, 0.18f, 0.18f, 0.9f, 0.3f, 0.05f,
                                         0.02f, 0.6f, 0.7f, 1.0f, 1.0f, 1.0f};
    for (const std::string& space : conv.color_space_names()) {
        std::vector<float> px = original;
        conv.convert_rgb(px.data(), px.size() / 3, kLinear, space);
        conv.convert_rgb(px.data(), px.size() / 3, space, kLinear);
        for (size_t i = 0; i < px.size(); ++i)
            EXPECT_NEAR(px[i], original[i], kTol) << "via '" << space << "' value " << i;
    }
}

TEST(ColorSpaceConverter, RgbaKeepsAlpha) {
    const ColorSpaceConverter conv;
    float rgba[8] = {0.5f, 0.5f, 0.5f, 0.25f, 1.0f, 0.0f, 0.0f, 0.75f};
    conv.convert_rgba(rgba, 2, "sRGB - Texture", "ACEScg");
    EXPECT_EQ(rgba[3], 0.25f);
    EXPECT_EQ(rgba[7], 0.75f);
    EXPECT_NEAR(rgba[4], 0.613097, 1e-5);
}

TEST(ColorSpaceConverter, UnknownSpaceNamesItAndListsValid) {
    const ColorSpaceConverter conv;
    float rgb[3] = {0.5f, 0.5f, 0.5f};
    try {
        conv.convert_rgb(rgb, 1, "sRGB Texture", kLinear);
        FAIL() << "expected std::runtime_error";
    } catch (const std::runtime_error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("'sRGB Texture'"), std::string::npos) << what;
        EXPECT_NE(what.find("'sRGB - Texture'"), std::string::npos) << what;
        EXPECT_NE(what.find("'ACEScg'"), std::string::npos) << what;
    }
    EXPECT_EQ(rgb[0], 0.5f);  // untouched on error
    EXPECT_THROW(conv.convert(rgb, 1, 2, kLinear, "ACEScg"), std::runtime_error);
}

TEST(ColorSpaceConverter, MissingConfigFileThrowsWithPath) {
    try {
        ColorSpaceConverter conv("/nonexistent/skinspace/config.ocio");
        FAIL() << "expected std::runtime_error";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent/skinspace/config.ocio"), std::string::npos)
            << e.what();
    }
}

}  // namespace
}  // namespace skinspace
