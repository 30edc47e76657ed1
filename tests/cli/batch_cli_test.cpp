// Issue 16: UDIM patterns and several inputs in one call of invert / edit / reconstruct, and
// --layout per-map, as a user runs them (the shipped table, --method flann, tiny tiles).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <stdexcept>

#include "image/exr_layers.h"
#include "support/cli.h"
#include "support/temp_dir.h"
#include "../../tools/skinspace/tile_pool.h"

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

// Every channel's pixels (the attributes hold a creation time).
std::map<std::string, std::vector<float>> pixels_of(const std::string& path) {
    LayeredExrReader r(path);
    std::map<std::string, std::vector<float>> px;
    std::vector<float*> planes;
    for (const auto& n : r.channel_names()) px[n].resize(size_t(r.width()) * size_t(r.height()));
    for (const auto& n : r.channel_names()) planes.push_back(px[n].data());
    r.read_rows(0, r.height(), r.channel_names(), planes);
    return px;
}

TEST(BatchCli, TilesInFlightWriteTheSequentialMapsAndReportInInputOrder) {
    testing::TempDir d;
    for (int t = 0; t < 3; ++t) write_tile(d.file("face." + std::to_string(1001 + t) + ".exr"), 1.0f - 0.15f * float(t));
    const std::string in = q(d.file("face.<UDIM>.exr"));
    auto r = run_cli("invert " + in + " -o " + q(d.file("seq.<UDIM>.exr")) + " --method flann --parallel-tiles 1", d.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_cli("invert " + in + " -o " + q(d.file("par.<UDIM>.exr")) + " --method flann --parallel-tiles 3", d.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("3 tiles in flight"), std::string::npos) << r.err;
    size_t at = 0;
    for (int t = 0; t < 3; ++t) {
        const std::string id = std::to_string(1001 + t);
        const size_t next = r.err.find("face." + id + ".exr -> ", at);
        EXPECT_NE(next, std::string::npos) << "tile " << id << " reported once, in input order: " << r.err;
        if (next != std::string::npos) at = next + 1;
        EXPECT_EQ(pixels_of(d.file("seq." + id + ".exr")), pixels_of(d.file("par." + id + ".exr"))) << id;
    }
    EXPECT_NE(r.err.find("total: 3 files, inverted 144 of 144 pixels"), std::string::npos) << r.err;
    for (const char* bad : {"0", "2x"}) {  // before any work; the other cases in TilePool
        r = run_cli("invert " + in + " -o " + q(d.file("x.<UDIM>.exr")) + " --parallel-tiles " + bad, d.path());
        EXPECT_NE(r.exit_code, 0) << bad;
        EXPECT_NE(r.err.find("--parallel-tiles '" + std::string(bad) + "' is not a number in [1, 1024] or auto"),
                  std::string::npos)
            << r.err;
        EXPECT_FALSE(fs::exists(d.file("x.1001.exr")));
    }
}

TEST(TilePool, InFlightIsCappedByTheTilesThreadsAndAvailableMemory) {
    using cli::tile_concurrency;
    constexpr uint64_t MB = uint64_t(1) << 20;
    EXPECT_EQ(tile_concurrency(0, 4, 100 * MB, 1024 * MB, 2).in_flight, 2) << "auto: a tile per thread";
    EXPECT_EQ(tile_concurrency(0, 4, 100 * MB, 1024 * MB, 2).threads_per_tile, 1);
    EXPECT_EQ(tile_concurrency(0, 2, 100 * MB, 1024 * MB, 16).in_flight, 2);
    EXPECT_EQ(tile_concurrency(0, 2, 100 * MB, 1024 * MB, 16).threads_per_tile, 8);
    EXPECT_EQ(tile_concurrency(0, 4, 400 * MB, 1024 * MB, 2).in_flight, 1) << "half of 1 GiB holds one";
    EXPECT_EQ(tile_concurrency(0, 4, 400 * MB, 1024 * MB, 2).threads_per_tile, 2);
    const auto four = tile_concurrency(4, 4, 100 * MB, 1024 * MB, 2);  // half of 1 GiB holds 5
    EXPECT_EQ(four.in_flight, 4);
    EXPECT_EQ(four.threads_per_tile, 1);
    const auto capped = tile_concurrency(4, 4, 300 * MB, 1024 * MB, 8);  // holds 1.7
    EXPECT_EQ(capped.in_flight, 1);
    EXPECT_EQ(capped.threads_per_tile, 8);
    EXPECT_NE(capped.why.find("capped by the available memory"), std::string::npos);
    EXPECT_EQ(tile_concurrency(8, 3, 1 * MB, 1024 * MB, 8).in_flight, 3) << "never more than the tiles";
    EXPECT_EQ(tile_concurrency(2, 3, 1 * MB, 0, 8).in_flight, 2) << "unknown memory: no cap";
    EXPECT_EQ(tile_concurrency(2, 3, 1 * MB, 0, 8).threads_per_tile, 4);
    EXPECT_EQ(cli::parse_parallel_tiles("auto"), 0);
    EXPECT_EQ(cli::parse_parallel_tiles("3"), 3);
    for (const char* bad : {"0", "-1", "x", "2x", "", "1025"})
        EXPECT_THROW(cli::parse_parallel_tiles(bad), std::invalid_argument) << bad;
}

TEST(TilePool, ReportsInOrderAndRethrowsTheFirstFailedTileAfterTheOnesBefore) {
    for (int in_flight : {1, 3}) {
        std::vector<size_t> reported;
        EXPECT_THROW(
            {
                try {
                    cli::run_tiles_in_order<size_t>(
                        6, in_flight, 1,
                        [](size_t t) {
                            if (t == 2 || t == 4) throw std::runtime_error("tile " + std::to_string(t));
                            return t * 10;
                        },
                        [&](size_t t, size_t v) {
                            EXPECT_EQ(v, t * 10);
                            reported.push_back(t);
                        });
                } catch (const std::runtime_error& e) {
                    EXPECT_STREQ(e.what(), "tile 2") << in_flight;
                    throw;
                }
            },
            std::runtime_error);
        EXPECT_EQ(reported, (std::vector<size_t>{0, 1})) << in_flight;
        reported.clear();
        cli::run_tiles_in_order<size_t>(
            5, in_flight, 1, [](size_t t) { return t * 10; }, [&](size_t t, size_t) { reported.push_back(t); });
        EXPECT_EQ(reported, (std::vector<size_t>{0, 1, 2, 3, 4})) << in_flight;
    }
}

}  // namespace
}  // namespace skinspace
