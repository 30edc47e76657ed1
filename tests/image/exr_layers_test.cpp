// Layered EXR I/O: exact round trips, windows, attributes, atomicity and damaged files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "image/exr_layers.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;

std::vector<float> random_plane(size_t n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> U(-2, 2);
    std::vector<float> v(n);
    for (float& x : v) x = U(rng);
    return v;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

TEST(ExrLayers, FloatRoundTripIsBitExactForEveryLosslessCompressionAndStripSize) {
    testing::TempDir dir;
    const int w = 37, h = 29;  // odd sizes: partial chunks of every compressor
    const size_t n = size_t(w) * h;
    auto a = random_plane(n, 1), b = random_plane(n, 2);
    a[5] = NAN;
    a[6] = INFINITY;
    for (const char* comp : {"none", "rle", "zips", "zip", "piz"})
        for (int strip : {1, 7, 29}) {
            const std::string path = dir.file(std::string("f_") + comp + std::to_string(strip) + ".exr");
            ExrWriteOptions o;
            o.compression = comp;
            LayeredExrWriter wr(path, {0, 0, w - 1, h - 1}, {{"params.a"}, {"params.b"}}, o);
            for (int y = 0; y < h; y += strip) {
                const int rows = std::min(strip, h - y);
                wr.write_rows(rows, {a.data() + size_t(y) * w, b.data() + size_t(y) * w});
            }
            wr.commit();
            LayeredExrReader rd(path);
            std::vector<float> ra(n), rb(n);
            rd.read_rows(0, h, {"params.a", "params.b"}, {ra.data(), rb.data()});
            EXPECT_TRUE(same_bits(a, ra)) << comp << " strip " << strip;
            EXPECT_TRUE(same_bits(b, rb)) << comp << " strip " << strip;
        }
}

TEST(ExrLayers, HalfChannelsStoreTheNearestHalfAndReadBackExactly) {
    testing::TempDir dir;
    const int w = 16, h = 8;
    const size_t n = size_t(w) * h;
    auto a = random_plane(n, 3);
    const std::string p1 = dir.file("h1.exr"), p2 = dir.file("h2.exr");
    {
        LayeredExrWriter wr(p1, {0, 0, w - 1, h - 1}, {{"x", true}});
        wr.write_rows(h, {a.data()});
        wr.commit();
    }
    LayeredExrReader r1(p1);
    EXPECT_TRUE(r1.channel_is_half("x"));
    std::vector<float> once(n), twice(n);
    r1.read_rows(0, h, {"x"}, {once.data()});
    // Half has an 11-bit significand: relative error <= 2^-11.
    for (size_t i = 0; i < n; ++i) EXPECT_LE(std::fabs(once[i] - a[i]), std::fabs(a[i]) * 0x1p-11f + 1e-7f);
    // Writing the half values again is exact (the round trip of a half file is lossless).
    {
        LayeredExrWriter wr(p2, {0, 0, w - 1, h - 1}, {{"x", true}});
        wr.write_rows(h, {once.data()});
        wr.commit();
    }
    LayeredExrReader(p2).read_rows(0, h, {"x"}, {twice.data()});
    EXPECT_TRUE(same_bits(once, twice));
}

TEST(ExrLayers, VectorisedHalfConversionGivesImathsBits) {
    std::vector<float> v = random_plane(1003, 9);
    for (float x : {0.0f, -0.0f, 65504.0f, 65520.0f, 1e-8f, 6.1e-5f, 5.96e-8f, 3e-8f, 1e9f, -1e9f, NAN, INFINITY,
                    -INFINITY, 1.0009765625f, 1.00048828125f, 1.00146484375f})
        v.push_back(x);  // specials, overflow, denormals, exact ties (round to even)
    std::vector<half> fast(v.size());
    floats_to_half(v.data(), fast.data(), v.size());
    for (size_t i = 0; i < v.size(); ++i) {
        const half ref(v[i]);
        if (ref.isNan()) EXPECT_TRUE(fast[i].isNan()) << v[i];
        else EXPECT_EQ(fast[i].bits(), ref.bits()) << "value " << v[i];
    }
}

TEST(ExrLayers, DataWindowAttributesAndChannelListSurvive) {
    testing::TempDir dir;
    const std::string path = dir.file("w.exr");
    ExrWriteOptions o;
    o.display_window = {0, 0, 99, 99};
    o.color_space = "ACEScg";
    o.attributes["skinspace:table"] = "lut/default.h5";
    std::vector<float> v(size_t(10) * 5, 0.25f);
    {
        LayeredExrWriter wr(path, {20, 30, 29, 34}, {{"params.melanin"}, {"fit.in_gamut", true}}, o);
        wr.write_rows(5, {v.data(), v.data()});
        wr.commit();
    }
    LayeredExrReader rd(path);
    EXPECT_EQ(rd.width(), 10);
    EXPECT_EQ(rd.height(), 5);
    EXPECT_EQ(rd.data_window().min_x, 20);
    EXPECT_EQ(rd.data_window().min_y, 30);
    EXPECT_EQ(rd.display_window().width(), 100);
    EXPECT_EQ(rd.attribute("colorSpace"), "ACEScg");
    EXPECT_EQ(rd.attribute("skinspace:table"), "lut/default.h5");
    EXPECT_TRUE(rd.has_channel("params.melanin"));
    EXPECT_TRUE(rd.has_channel("fit.in_gamut"));
    std::vector<float> back(v.size());
    rd.read_rows(2, 3, {"params.melanin"}, {back.data()});
    EXPECT_FLOAT_EQ(back[0], 0.25f);
    try {
        rd.read_rows(0, 1, {"params.blood"}, {back.data()});
        FAIL() << "a missing channel must throw";
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("params.blood"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("params.melanin"), std::string::npos) << "lists the channels present";
    }
}

TEST(ExrLayers, AnUncommittedWriterLeavesNoFileAndNoTemporary) {
    testing::TempDir dir;
    const std::string path = dir.file("never.exr");
    std::vector<float> v(16, 1.0f);
    {
        LayeredExrWriter wr(path, {0, 0, 3, 3}, {{"Y"}});
        wr.write_rows(2, {v.data()});
        // destroyed after 2 of 4 rows (as on an exception mid-image)
    }
    EXPECT_FALSE(fs::exists(path));
    EXPECT_TRUE(fs::is_empty(dir.path())) << "the temporary must be removed too";
}

TEST(ExrLayers, UnwritableDirectoryAndEmptyImageAreClearErrors) {
    testing::TempDir dir;
    try {
        LayeredExrWriter wr(dir.file("no/such/dir/out.exr"), {0, 0, 3, 3}, {{"Y"}});
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("out.exr"), std::string::npos) << e.what();
    }
    EXPECT_THROW(LayeredExrWriter(dir.file("e.exr"), {0, 0, -1, -1}, {{"Y"}}), std::invalid_argument);
    EXPECT_THROW(ExrWriteOptions o; o.compression = "dwaa"; LayeredExrWriter(dir.file("d.exr"), {0, 0, 1, 1}, {{"Y"}}, o),
                 std::invalid_argument);
}

TEST(ExrLayers, TruncatedAndForeignFilesNameTheFile) {
    testing::TempDir dir;
    const std::string good = dir.file("g.exr");
    const int w = 64, h = 64;
    auto a = random_plane(size_t(w) * h, 4);
    {
        LayeredExrWriter wr(good, {0, 0, w - 1, h - 1}, {{"R"}});
        wr.write_rows(h, {a.data()});
        wr.commit();
    }
    const auto size = fs::file_size(good);
    for (double keep : {0.9, 0.5, 0.1, 0.01}) {
        const std::string cut = dir.file("cut.exr");
        fs::copy_file(good, cut, fs::copy_options::overwrite_existing);
        fs::resize_file(cut, uintmax_t(double(size) * keep));
        std::vector<float> out(a.size());
        try {
            LayeredExrReader rd(cut);
            rd.read_rows(0, h, {"R"}, {out.data()});
            ADD_FAILURE() << "a file cut to " << keep << " of its size read without error";
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("cut.exr"), std::string::npos) << e.what();
        }
    }
    const std::string txt = dir.file("t.exr");
    std::ofstream(txt) << "not an image";
    EXPECT_THROW(LayeredExrReader{txt}, std::runtime_error);
    EXPECT_THROW(LayeredExrReader{dir.file("missing.exr")}, std::runtime_error);
}

// A header that declares more than the file holds is refused before OpenEXR allocates what it
// declares (the image_input fuzz target found OpenEXR 3.1 allocating 1.8 GB for a 4 KB file;
// its input is tests/fuzz/image_input/regressions/oom-*).
TEST(ExrLayers, HeaderSizesBeyondTheFileAreRefusedBeforeAllocation) {
    testing::TempDir dir;
    const std::string good = dir.file("g.exr");
    {
        std::vector<float> a(16 * 16, 0.5f);
        LayeredExrWriter wr(good, {0, 0, 15, 15}, {{"R"}});
        wr.write_rows(16, {a.data()});
        wr.commit();
    }
    std::string bytes;
    {
        std::ifstream in(good, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), {});
    }
    auto expect_refused = [&](const std::string& content, const char* what) {
        const std::string p = dir.file("bad.exr");
        std::ofstream(p, std::ios::binary) << content;
        try {
            LayeredExrReader rd(p);
            ADD_FAILURE() << "read a file whose " << what;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find("bad.exr"), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find("damaged or truncated EXR"), std::string::npos) << e.what();
        }
    };
    // An opaque attribute of 0x70000000 bytes first in the header.
    std::string huge = bytes.substr(0, 8) + std::string("junk\0opaque\0", 12) + std::string("\x00\x00\x00\x70", 4) +
                       bytes.substr(8);
    expect_refused(huge, "attribute is larger than the file");
    // A negative size.
    std::string neg = bytes.substr(0, 8) + std::string("junk\0opaque\0", 12) + std::string("\xff\xff\xff\xff", 4) +
                      bytes.substr(8);
    expect_refused(neg, "attribute size is negative");
    // A data window of 2^30 lines in a file of a few hundred bytes.
    const size_t dw = bytes.find("dataWindow");
    ASSERT_NE(dw, std::string::npos);
    std::string tall = bytes;
    const size_t ymax = dw + std::strlen("dataWindow") + 1 + std::strlen("box2i") + 1 + 4 + 12;
    tall[ymax + 3] = 0x40;  // yMax = 0x4000000f
    expect_refused(tall, "data window cannot be indexed");
    // The header cut inside its attribute list.
    expect_refused(bytes.substr(0, 40), "header ends early");
    // The original still reads.
    EXPECT_NO_THROW(LayeredExrReader{good});
}

}  // namespace
}  // namespace skinspace
