// Reading user images: formats, bit depths, layers, channel counts, default colour spaces.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <OpenImageIO/imageio.h>

#include "image/exr_layers.h"
#include "image/rgb_reader.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

// Writes a w x h image with `channels` channels of `type`; pixel (x, y) channel c holds
// value(x, y, c) (quantised by the type).
template <class F>
void write_oiio(const std::string& path, int w, int h, int channels, OIIO::TypeDesc type, F value) {
    std::vector<float> px(size_t(w) * h * channels);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < channels; ++c) px[(size_t(y) * w + x) * channels + c] = value(x, y, c);
    auto out = OIIO::ImageOutput::create(path);
    ASSERT_TRUE(out) << OIIO::geterror();
    OIIO::ImageSpec spec(w, h, channels, type);
    spec.attribute("oiio:UnassociatedAlpha", 1);  // the colour as given, alpha beside it
    ASSERT_TRUE(out->open(path, spec)) << out->geterror();
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data())) << out->geterror();
    out->close();
}

// Smooth (JPEG-friendly), on the 8-bit grid, below 1.
float ramp(int x, int y, int c) { return float(x * 5 + y * 5 + c * 40) / 255.0f; }

TEST(RgbReader, IntegerFormatsAreNormalisedAndDefaultToSrgbTexture) {
    testing::TempDir dir;
    struct Case {
        const char* name;
        OIIO::TypeDesc type;
        int channels;
        float tol;
    };
    // 8-bit PNG / TIFF exact to 1/255 steps; JPEG is lossy (tolerance of its quantisation).
    for (const Case& c : {Case{"a.png", OIIO::TypeDesc::UINT8, 3, 1e-6f}, Case{"b.png", OIIO::TypeDesc::UINT16, 4, 1e-6f},
                          Case{"c.tif", OIIO::TypeDesc::UINT16, 3, 1e-6f}, Case{"d.tif", OIIO::TypeDesc::UINT8, 4, 1e-6f},
                          Case{"e.jpg", OIIO::TypeDesc::UINT8, 3, 0.03f}}) {
        const std::string path = dir.file(c.name);
        write_oiio(path, 20, 10, c.channels, c.type, [](int x, int y, int ch) { return ch == 3 ? 0.5f : ramp(x, y, ch); });
        auto r = open_rgb_image(path);
        EXPECT_EQ(r->width(), 20);
        EXPECT_EQ(r->height(), 10);
        EXPECT_EQ(r->default_color_space(), "sRGB - Texture") << c.name;
        std::vector<float> rgb(3 * 20 * 10);
        r->read_rows(0, 10, rgb.data());
        double worst = 0;
        for (int y = 0; y < 10; ++y)
            for (int x = 0; x < 20; ++x)
                for (int ch = 0; ch < 3; ++ch)
                    worst = std::max(worst, double(std::fabs(rgb[(size_t(y) * 20 + x) * 3 + ch] - ramp(x, y, ch))));
        // Alpha 0.5 must not have been multiplied into the colour.
        EXPECT_LE(worst, c.tol) << c.name;
        // Strips read the same values.
        std::vector<float> part(3 * 20 * 3);
        r->read_rows(4, 3, part.data());
        for (size_t i = 0; i < part.size(); ++i) EXPECT_EQ(part[i], rgb[3 * 20 * 4 + i]) << c.name;
    }
}

TEST(RgbReader, FloatTiffDefaultsToLinear) {
    testing::TempDir dir;
    const std::string path = dir.file("f.tif");
    write_oiio(path, 4, 4, 3, OIIO::TypeDesc::FLOAT, [](int, int, int c) { return 0.1f * float(c + 1); });
    auto r = open_rgb_image(path);
    EXPECT_EQ(r->default_color_space(), "Linear Rec.709 (sRGB)");
    std::vector<float> rgb(48);
    r->read_rows(0, 4, rgb.data());
    EXPECT_FLOAT_EQ(rgb[2], 0.3f);
}

TEST(RgbReader, ExrLayersAreChosenByNameAndDataWindowsRespected) {
    testing::TempDir dir;
    const std::string path = dir.file("layers.exr");
    const int w = 6, h = 4;
    std::vector<float> v(size_t(w) * h);
    std::vector<std::vector<float>> planes;
    std::vector<ExrChannelSpec> ch;
    int k = 0;
    for (const char* layer : {"diffuse", "specular"})
        for (const char* c : {"R", "G", "B", "A"}) {
            ch.push_back({std::string(layer) + "." + c, true});
            planes.emplace_back(size_t(w) * h, 0.125f * float(++k));
        }
    std::vector<const float*> ptr;
    for (auto& p : planes) ptr.push_back(p.data());
    {
        LayeredExrWriter wr(path, {10, 20, 10 + w - 1, 20 + h - 1}, ch);
        wr.write_rows(h, ptr);
        wr.commit();
    }
    // Two RGB layers and no plain R, G, B: ambiguous, the error lists both.
    try {
        open_rgb_image(path);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("diffuse"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("specular"), std::string::npos) << e.what();
    }
    auto r = open_rgb_image(path, "specular");
    EXPECT_EQ(r->width(), w);
    EXPECT_EQ(r->height(), h);
    EXPECT_TRUE(r->half_exact());
    std::vector<float> rgb(3 * size_t(w) * h);
    r->read_rows(0, h, rgb.data());
    EXPECT_FLOAT_EQ(rgb[0], 0.125f * 5);
    EXPECT_FLOAT_EQ(rgb[2], 0.125f * 7);
    EXPECT_THROW(open_rgb_image(path, "beauty"), std::runtime_error);
}

// Only the documented formats, each read by its extension's reader alone: a PNG renamed .jpg is
// refused as a damaged JPEG (left to itself OpenImageIO would probe every reader it has, and
// some decode a whole image on open: the image_input fuzz target found a 1 KB "WebP" that took
// minutes), and other extensions are refused with the list of supported ones.
TEST(RgbReader, OnlyExrPngJpegTiffAreReadEachByItsExtensionsReader) {
    testing::TempDir dir;
    const std::string png = dir.file("a.png");
    write_oiio(png, 8, 8, 3, OIIO::TypeDesc::UINT8, [](int x, int y, int c) { return ramp(x, y, c); });
    const std::string renamed = dir.file("a.jpg");
    std::filesystem::copy_file(png, renamed);
    try {
        open_rgb_image(renamed);
        FAIL() << "read a PNG named .jpg";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("as jpeg"), std::string::npos) << e.what();
    }
    const std::string bmp = dir.file("b.bmp");
    write_oiio(bmp, 8, 8, 3, OIIO::TypeDesc::UINT8, [](int x, int y, int c) { return ramp(x, y, c); });
    for (const std::string& path : {bmp, dir.file("c.webp"), dir.file("noextension")}) {
        std::filesystem::copy_file(png, path, std::filesystem::copy_options::skip_existing);
        try {
            open_rgb_image(path);
            FAIL() << "read " << path;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("give an EXR, PNG, JPEG or TIFF"), std::string::npos) << e.what();
        }
    }
    const std::string fake_exr = dir.file("f.exr");  // a PNG named .exr
    std::filesystem::copy_file(png, fake_exr);
    try {
        open_rgb_image(fake_exr);
        FAIL() << "read a PNG named .exr";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("no OpenEXR magic number"), std::string::npos) << e.what();
    }
    const std::string upper = dir.file("A.PNG");
    std::filesystem::copy_file(png, upper);
    EXPECT_NO_THROW(open_rgb_image(png));
    EXPECT_NO_THROW(open_rgb_image(upper));
}

TEST(RgbReader, TooFewChannelsEmptyAndMissingFilesAreClearErrors) {
    testing::TempDir dir;
    const std::string grey = dir.file("grey.png");
    write_oiio(grey, 8, 8, 1, OIIO::TypeDesc::UINT8, [](int x, int, int) { return float(x) / 8; });
    try {
        open_rgb_image(grey);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("1 channel"), std::string::npos) << e.what();
    }
    const std::string empty = dir.file("empty.png");
    std::ofstream(empty).close();
    EXPECT_THROW(open_rgb_image(empty), std::runtime_error);
    EXPECT_THROW(open_rgb_image(dir.file("none.png")), std::runtime_error);
    // A single-channel EXR (luminance only).
    const std::string y = dir.file("y.exr");
    std::vector<float> v(16, 0.5f);
    {
        LayeredExrWriter wr(y, {0, 0, 3, 3}, {{"Y"}});
        wr.write_rows(4, {v.data()});
        wr.commit();
    }
    try {
        open_rgb_image(y);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("no R, G, B"), std::string::npos) << e.what();
    }
}

TEST(RgbReader, MasksReadAsWeightsAndMustMatchTheImageSize) {
    testing::TempDir dir;
    const std::string m = dir.file("m.png");
    write_oiio(m, 10, 6, 1, OIIO::TypeDesc::UINT8, [](int x, int, int) { return x < 5 ? 0.0f : 1.0f; });
    auto w = read_mask_image(m, 10, 6);
    ASSERT_EQ(w.size(), 60u);
    EXPECT_EQ(w[0], 0.0f);
    EXPECT_EQ(w[9], 1.0f);
    try {
        read_mask_image(m, 12, 6);
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("10 x 6"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("12 x 6"), std::string::npos) << e.what();
    }
}

}  // namespace
}  // namespace skinspace
