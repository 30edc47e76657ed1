// Issue 17's matrix, damaged and mismatched files: cut or lying images, maps with NaN / forged
// values or another table's id, previews that cannot be written, bakes that cannot succeed.
// Every input is made in the test's temporary directory; each case asserts the exit code, one
// "skinspace: error:" line (or the stated warning), the inputs' bytes unchanged and nothing left.
#include <gtest/gtest.h>

#include <cmath>
#include <fcntl.h>
#include <fstream>
#include <sys/file.h>

#include <OpenImageIO/imageio.h>

#include "core/checksum.h"
#include "image/exr_layers.h"
#include "image/map_layers.h"
#include "inverse/rgb_cache.h"
#include "support/full_disk.h"
#include "support/safety.h"
#include "support/temp_dir.h"
#include "table/table_io.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;
using testing::expect_one_line_error;
using testing::run_measured;
using testing::snapshot;

std::string q(const std::string& s) { return "'" + s + "'"; }

void write_8bit(const std::string& path, int w, int h) {
    std::vector<uint8_t> px(size_t(w) * size_t(h) * 3);
    for (size_t i = 0; i < px.size(); ++i) px[i] = uint8_t(100 + (i * 37) % 90);  // noisy: JPEG keeps its size
    auto out = OIIO::ImageOutput::create(path);
    OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
    ASSERT_TRUE(out && out->open(path, spec) && out->write_image(OIIO::TypeDesc::UINT8, px.data()) && out->close());
}

void cut_in_half(const std::string& path) { fs::resize_file(path, fs::file_size(path) / 2); }

uint32_t crc32(const unsigned char* p, size_t n) {  // PNG's CRC (ISO 3309), bitwise
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; ++i) {
        c ^= p[i];
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
}

void put_be32(std::string& s, size_t at, uint32_t v) {
    for (int k = 0; k < 4; ++k) s[at + size_t(k)] = char((v >> (24 - 8 * k)) & 0xFF);
}

class DamagedInput : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        s_dir = std::make_unique<testing::TempDir>();
        s_table = testing::bake_tiny_table(*s_dir);
        ASSERT_FALSE(s_table.empty());
        s_table_id = hex64(table_identity(read_table(s_table)));
        // The footprint of a healthy small image inversion (start-up, the image plugin, the tiny
        // table): what a refusal from the header must stay close to.
        write_8bit(s_dir->file("ok.png"), 4, 4);
        s_baseline_kb = run_measured("invert " + q(s_dir->file("ok.png")) + " -o " + q(s_dir->file("ok.exr")) +
                                         " --method flann --table " + q(s_table),
                                     s_dir->path()).peak_rss_kb;
    }
    static void TearDownTestSuite() { s_dir.reset(); }
    std::string f(const std::string& name) const { return m_dir.file(name); }
    testing::MeasuredResult cli(const std::string& args) {
        return run_measured(args + " --table " + q(s_table), m_dir.path().string());
    }
    void expect_unchanged(const std::map<std::string, std::string>& before, const std::string& what) {
        EXPECT_EQ(snapshot(m_dir.path().string()), before) << what << ": inputs changed, or a file was left";
    }
    // A 4 x 4 maps EXR at the table's default tone; pixel 0 NaN occlusion, 1 occlusion 1e30,
    // 2 NaN melanin (when `damaged`).
    void write_maps(const std::string& path, const std::string& table_id, bool damaged) {
        const size_t n = 16;
        const float tone[6] = {0.05f, 0.7f, 0.02f, 0.75f, 100.0f, 0.9f};
        std::vector<std::vector<float>> planes(6);
        for (int c = 0; c < 6; ++c) planes[size_t(c)].assign(n, tone[c]);
        if (damaged) {
            planes[5][0] = NAN;
            planes[5][1] = 1e30f;
            planes[0][2] = NAN;
        }
        std::vector<ExrChannelSpec> ch;
        for (const char* name : kParamLayers) ch.push_back({name, false});
        ch.push_back({kOcclusionLayer, false});
        ExrWriteOptions o;
        if (!table_id.empty()) o.attributes[kAttrTableId] = table_id;
        LayeredExrWriter w(path, {0, 0, 3, 3}, ch, o);
        std::vector<const float*> p;
        for (auto& v : planes) p.push_back(v.data());
        w.write_rows(4, p);
        w.commit();
    }
    static std::unique_ptr<testing::TempDir> s_dir;
    static std::string s_table, s_table_id;
    static long s_baseline_kb;
    testing::TempDir m_dir;
};
std::unique_ptr<testing::TempDir> DamagedInput::s_dir;
std::string DamagedInput::s_table, DamagedInput::s_table_id;
long DamagedInput::s_baseline_kb = 0;

TEST_F(DamagedInput, TruncatedJpegAndPngAreErrorsNotGreyRows) {
    write_8bit(f("face.jpg"), 64, 64);
    write_8bit(f("face.png"), 64, 64);
    ASSERT_EQ(cli("invert " + q(f("face.jpg")) + " -o " + q(f("ok.exr")) + " -q").exit_code, 0);
    fs::remove(f("ok.exr"));
    fs::copy_file(f("face.jpg"), f("head.jpg"));
    fs::resize_file(f("head.jpg"), 330);  // inside its header: OpenImageIO reports two errors
    cut_in_half(f("face.jpg"));
    cut_in_half(f("face.png"));
    const auto before = snapshot(m_dir.path().string());
    expect_one_line_error(cli("invert " + q(f("face.jpg")) + " -o " + q(f("m.exr"))), "truncated JPEG", "half a JPEG");
    expect_one_line_error(cli("invert " + q(f("face.png")) + " -o " + q(f("m.exr"))), "truncated PNG", "half a PNG");
    expect_one_line_error(cli("invert " + q(f("head.jpg")) + " -o " + q(f("m.exr"))), "cannot read image", "JPEG header");
    expect_unchanged(before, "truncated images");
}

TEST_F(DamagedInput, ImageHeadersThatLieAboutTheirSizeAreRefusedBeforeDecoding) {
    write_8bit(f("a.png"), 16, 16);
    write_8bit(f("b.png"), 16, 16);
    // IHDR starts at byte 8: length, "IHDR", width, height, ..., CRC over type + data.
    for (const auto& [name, side] : {std::pair<std::string, uint32_t>{"a.png", 100000}, {"b.png", 65535}}) {
        std::string s = testing::slurp(f(name));
        put_be32(s, 16, side);
        put_be32(s, 20, side);
        put_be32(s, 29, crc32(reinterpret_cast<const unsigned char*>(s.data()) + 12, 17));
        std::ofstream(f(name), std::ios::binary) << s;
    }
    // An EXR whose data window claims 60000 x 60000.
    {
        std::vector<float> v(16, 0.3f);
        LayeredExrWriter w(f("c.exr"), {0, 0, 3, 3}, {{"R", true}, {"G", true}, {"B", true}});
        w.write_rows(4, {v.data(), v.data(), v.data()});
        w.commit();
        std::string s = testing::slurp(f("c.exr"));
        const size_t at = s.find(std::string("dataWindow\0box2i\0", 17));
        ASSERT_NE(at, std::string::npos);
        for (int k : {2, 3}) {  // xmax, ymax (little-endian int32)
            const uint32_t v59999 = 59999;
            std::memcpy(&s[at + 17 + 4 + 4 * size_t(k)], &v59999, 4);
        }
        std::ofstream(f("c.exr"), std::ios::binary) << s;
    }
    const auto before = snapshot(m_dir.path().string());
    for (const char* name : {"a.png", "b.png", "c.exr"}) {
        const auto r = cli("invert " + q(f(name)) + " -o " + q(f("m.exr")));
        EXPECT_EQ(r.exit_code, 1) << name << ": " << r.err;
        EXPECT_EQ(r.err.rfind("skinspace: error: ", 0), 0u) << r.err;
        // Refused from the header: nothing near the 1.1-1.8 GB the decoders used to allocate.
        EXPECT_LT(r.peak_rss_kb, s_baseline_kb + 128 * 1024) << name;
    }
    expect_unchanged(before, "lying headers");
}

TEST_F(DamagedInput, InvalidMapPixelsAreCountedFlaggedAndRenderedBlack) {
    write_maps(f("m.exr"), s_table_id, true);
    const auto r = cli("reconstruct -q " + q(f("m.exr")) + " -o " + q(f("albedo.exr")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("3 of 16 pixels"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("params (1) or occlusion (2)"), std::string::npos) << r.err;
    LayeredExrReader out(f("albedo.exr"));
    std::vector<float> R(16), invalid(16);
    out.read_rows(0, 4, {"R", "fit.invalid"}, {R.data(), invalid.data()});
    for (size_t i = 0; i < 16; ++i) {
        EXPECT_EQ(invalid[i], i < 3 ? 1.0f : 0.0f) << i;
        if (i < 3) EXPECT_EQ(R[i], 0.0f) << i;
        else EXPECT_TRUE(std::isfinite(R[i]) && R[i] > 0) << i << " " << R[i];
    }
    // edit leaves the invalid pixels as they are (a later reconstruct flags them again).
    const auto e = cli("edit " + q(f("m.exr")) + " --melanin x1.2 -o " + q(f("edited.exr")));
    ASSERT_EQ(e.exit_code, 0) << e.err;
    EXPECT_NE(e.err.find("left unedited"), std::string::npos) << e.err;
    LayeredExrReader ed(f("edited.exr"));
    std::vector<float> mel(16);
    ed.read_rows(0, 4, {"params.melanin"}, {mel.data()});
    EXPECT_TRUE(std::isnan(mel[2]));
    EXPECT_NEAR(mel[5], 0.06f, 1e-5);
}

TEST_F(DamagedInput, MapsOfAnotherTableAreRefusedUnlessForced) {
    write_maps(f("forged.exr"), "0123456789abcdef", false);
    write_maps(f("noid.exr"), "", false);
    auto before = snapshot(m_dir.path().string());
    for (const std::string& cmd : {"reconstruct " + q(f("forged.exr")) + " -o " + q(f("out.exr")),
                                   "edit " + q(f("forged.exr")) + " --blood +0.01 -o " + q(f("out.exr"))}) {
        expect_one_line_error(cli(cmd), "was made with table id 0123456789abcdef", cmd);
        expect_one_line_error(cli(cmd), "--force-table", cmd);
    }
    expect_one_line_error(cli("reconstruct " + q(f("noid.exr")) + " -o " + q(f("noid.exr"))),
                          "is the same file as input", "reconstruct over its input");
    expect_unchanged(before, "refused maps");
    auto r = cli("reconstruct -q --force-table " + q(f("forged.exr")) + " -o " + q(f("out.exr")));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("skinspace: warning: "), std::string::npos) << r.err;
    r = cli("reconstruct -q " + q(f("noid.exr")) + " -o " + q(f("out2.exr")));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("records no table id"), std::string::npos) << r.err;
}

TEST_F(DamagedInput, AnImageOutputOverItsInputOrUnwritablePreviewsLeaveNothing) {
    write_8bit(f("x.png"), 16, 16);
    std::ofstream(f("file")) << "a regular file";
    const auto before = snapshot(m_dir.path().string());
    expect_one_line_error(cli("invert " + q(f("x.png")) + " -o " + q(f("x.png"))), "is the same file as input",
                          "invert over its input");
    expect_one_line_error(cli("invert " + q(f("x.png")) + " -o " + q(f("m.exr")) + " --previews " + q(f("file/p"))),
                          "preview directory", "previews under a file");
    expect_unchanged(before, "image outputs");
}

TEST_F(DamagedInput, BakesThatCannotSucceedFailBeforeAnyWork) {
    const std::string model = testing::root() + "/config/model.toml";
    auto config = [&](const std::string& name, int nodes, const std::string& wavelengths, int walks) {
        std::ofstream c(f(name));
        c << "[bake]\nmodel = \"" << model << "\"\nseed = 1\nwalks = " << walks << "\npca_components = 0\nwavelengths = \""
          << wavelengths << "\"\n";
        for (const char* axis : {"melanin", "eumelanin_ratio", "blood", "oxygenation", "thickness_um"})
            c << "[grid." << axis << "]\nnodes = " << nodes << "\nwarp = \"linear\"\n";
        return f(name);
    };
    const std::string huge = config("huge.toml", 512, "380:1000:20", 1000);
    const std::string fine = config("fine.toml", 2, "380:1000:0.0001", 100000);  // 6.2e6 x 1e5 walks
    const std::string ok = config("ok.toml", 2, "500:520:20", 1000);
    fs::create_directory(f("dir.h5"));
    const int lock = ::open(f("busy.h5.lock").c_str(), O_RDWR | O_CREAT, 0644);  // another bake's lock
    ASSERT_EQ(::flock(lock, LOCK_EX | LOCK_NB), 0);
    const auto before = snapshot(m_dir.path().string());
    const std::pair<std::string, std::string> cases[] = {
        {"bake --quiet --config " + q(huge) + " -o " + q(f("a.h5")), "of memory, this machine has"},
        {"bake --quiet --config " + q(fine) + " -o " + q(f("a.h5")), "give --yes"},
        {"bake --quiet --config " + q(ok) + " -o " + q(f("dir.h5")), "is a directory"},
        {"bake --quiet --config " + q(ok) + " -o " + q(f("busy.h5")), "another run is writing"},
    };
    for (const auto& [args, needle] : cases) expect_one_line_error(run_measured(args, m_dir.path().string()), needle, args);
    expect_unchanged(before, "refused bakes");  // no checkpoint folder, table or lock file left
    ::close(lock);
}

TEST_F(DamagedInput, PreviewsOnAFullDiskFailTheRunAndLeaveNeitherPreviewsNorMaps) {
    write_8bit(f("x.png"), 48, 48);
    testing::TinyTmpfs disk(m_dir.path() / "previews", 12 * 1024);  // a few previews fit, not all
    if (!disk.ok()) GTEST_SKIP() << "mounting a tmpfs needs root";
    const auto r = cli("invert -q " + q(f("x.png")) + " -o " + q(f("m.exr")) + " --previews " + q(f("previews")));
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("skinspace: error: cannot write '"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(f("m.exr")));
    EXPECT_TRUE(fs::is_empty(f("previews"))) << "previews left on the full disk";
}

TEST_F(DamagedInput, AShiftedExrDataWindowIsKeptByInvert) {
    std::vector<float> v(12, 0.3f);
    ExrWriteOptions o;
    o.display_window = {0, 0, 99, 99};
    {
        LayeredExrWriter w(f("shifted.exr"), {10, 20, 13, 22}, {{"R", true}, {"G", true}, {"B", true}}, o);
        w.write_rows(3, {v.data(), v.data(), v.data()});
        w.commit();
    }
    ASSERT_EQ(cli("invert -q " + q(f("shifted.exr")) + " -o " + q(f("m.exr"))).exit_code, 0);
    LayeredExrReader maps(f("m.exr"));
    EXPECT_EQ(maps.data_window().min_x, 10);
    EXPECT_EQ(maps.data_window().min_y, 20);
    EXPECT_EQ(maps.data_window().max_x, 13);
    EXPECT_EQ(maps.display_window().max_y, 99);
}

}  // namespace
}  // namespace skinspace
