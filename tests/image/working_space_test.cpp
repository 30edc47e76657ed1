// The working-space converter: shipped config, explicit config, $OCIO, unknown names.
#include <gtest/gtest.h>

#include <cstdlib>

#include "color/ocio_convert.h"
#include "image/working_space.h"

namespace skinspace {
namespace {

TEST(WorkingSpace, SrgbTextureDecodesToLinearAndBack) {
    WorkingSpaceConverter c("", "sRGB - Texture");
    EXPECT_FALSE(c.identity());
    // Enough pixels for several parallel chunks (the first runs outside the OpenMP loop).
    std::vector<float> px(3 * 200000, 0.5f);
    c.to_working(px.data(), px.size() / 3);
    for (size_t i = 0; i < px.size(); i += 9973) EXPECT_NEAR(px[i], 0.214041f, 1e-5f) << i;
    c.from_working(px.data(), px.size() / 3);
    EXPECT_NEAR(px.back(), 0.5f, 1e-5f);
    EXPECT_TRUE(WorkingSpaceConverter("", "scene_linear").identity());
}

TEST(WorkingSpace, ExplicitConfigAndOcioEnvironmentAreUsed) {
    const std::string path = default_ocio_config_path();
    EXPECT_EQ(WorkingSpaceConverter(path, "ACEScg").config_path(), path);
    ::setenv("OCIO", path.c_str(), 1);
    EXPECT_EQ(WorkingSpaceConverter("", "ACEScg").config_path(), path);
    ::setenv("OCIO", "/nonexistent/studio.ocio", 1);
    EXPECT_THROW(WorkingSpaceConverter("", "ACEScg"), std::runtime_error);
    ::unsetenv("OCIO");
}

TEST(WorkingSpace, UnknownSpaceListsTheValidNames) {
    try {
        WorkingSpaceConverter("", "Rec.2020 Gamma");
        FAIL();
    } catch (const std::exception& e) {
        const std::string m = e.what();
        EXPECT_NE(m.find("Rec.2020 Gamma"), std::string::npos) << m;
        EXPECT_NE(m.find("sRGB - Texture"), std::string::npos) << m;
    }
}

}  // namespace
}  // namespace skinspace
