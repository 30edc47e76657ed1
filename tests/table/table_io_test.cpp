#include "table/table_io.h"

#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

#include "bake/bake.h"
#include "bake/table_fixtures.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;

class TableIo : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        dir = new testing::TempDir();
        BakeConfig c = testing::tiny_bake(2000, "420,560,700,940", 3);
        BakeOptions o;
        o.output = dir->file("t.h5");
        o.progress = false;
        run_bake(c, o);
    }
    static void TearDownTestSuite() { delete dir; }
    static testing::TempDir* dir;
};
testing::TempDir* TableIo::dir = nullptr;

TEST_F(TableIo, RoundTripsAndReconstructsSpectra) {
    SkinTable t = read_table(dir->file("t.h5"));
    EXPECT_EQ(t.nodes(), 108u);
    EXPECT_EQ(t.wavelengths(), 4u);
    EXPECT_EQ(t.pca_components, 3);
    EXPECT_EQ(t.spectra_stderr.size(), 108u * 4);
    std::vector<float> s(4);
    t.spectrum(0, s.data());
    for (float v : s) {
        EXPECT_GT(v, 0);
        EXPECT_LT(v, 1);
    }
    write_table(t, dir->file("copy.h5"));
    SkinTable u = read_table(dir->file("copy.h5"));
    EXPECT_EQ(t.coefficients, u.coefficients);
    EXPECT_EQ(t.provenance.created_utc, u.provenance.created_utc);
}

TEST_F(TableIo, StderrCodeIsWithinOneStep) {
    for (float se : {1e-7f, 3.3e-5f, 1e-3f, 0.02f, 0.5f}) {
        float back = decode_stderr(encode_stderr(se));
        EXPECT_NEAR(std::log10(back), std::log10(se), kStderrLog10Step / 2 + 1e-6) << se;
    }
    EXPECT_EQ(decode_stderr(encode_stderr(0.f)), 0.f);
}

TEST_F(TableIo, EveryBitFlipIsReportedOrHarmless) {
    // Flip one bit at many offsets: each flipped file either fails to load with a message that
    // names the problem, or loads to exactly the same numbers (the flip hit unused bytes).
    std::ifstream f(dir->file("t.h5"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), {});
    SkinTable good = read_table(dir->file("t.h5"));
    int reported = 0, harmless = 0;
    for (size_t off = 64; off < bytes.size(); off += bytes.size() / 97 + 1) {
        std::string b = bytes;
        b[off] = char(b[off] ^ 0x10);
        std::string p = dir->file("flip.h5");
        std::ofstream(p, std::ios::binary) << b;
        try {
            SkinTable t = read_table(p);
            EXPECT_EQ(t.coefficients, good.coefficients) << "offset " << off;
            EXPECT_EQ(t.rgb_linear, good.rgb_linear) << "offset " << off;
            EXPECT_EQ(t.spectra_stderr, good.spectra_stderr) << "offset " << off;
            ++harmless;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
            ++reported;
        }
    }
    EXPECT_GT(reported, 10) << "harmless " << harmless;
}

TEST_F(TableIo, FlipInsideADatasetNamesIt) {
    SkinTable t = read_table(dir->file("t.h5"));
    // Find the stored bytes of one (uncompressed) dataset in the file and flip one bit.
    std::ifstream f(dir->file("t.h5"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), {});
    std::string needle(reinterpret_cast<const char*>(t.mean_ln_r.data()), t.mean_ln_r.size() * sizeof(float));
    size_t at = bytes.find(needle);
    ASSERT_NE(at, std::string::npos);
    bytes[at + 5] = char(bytes[at + 5] ^ 0x01);
    std::ofstream(dir->file("flip2.h5"), std::ios::binary) << bytes;
    try {
        read_table(dir->file("flip2.h5"));
        FAIL();
    } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find("checksum mismatch in dataset 'mean_ln_r'"), std::string::npos) << e.what();
    }
    EXPECT_NE(verify_table(dir->file("flip2.h5")).find("mean_ln_r"), std::string::npos);
}

TEST_F(TableIo, TruncatedAndForeignFilesAreRefused) {
    std::ifstream f(dir->file("t.h5"), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(f)), {});
    std::ofstream(dir->file("trunc.h5"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    EXPECT_THROW(read_table(dir->file("trunc.h5")), std::runtime_error);
    std::ofstream(dir->file("text.h5")) << "not a table\n";
    EXPECT_THROW(read_table(dir->file("text.h5")), std::runtime_error);
    EXPECT_THROW(read_table(dir->file("missing.h5")), std::runtime_error);
}

}  // namespace
}  // namespace skinspace
