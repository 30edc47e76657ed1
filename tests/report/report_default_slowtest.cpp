// The acceptance run: the three reports for the shipped table (lut/default.h5) with both files
// of ../shared/data/measured, each page loaded in headless Chromium with every figure decoded.
// Slow (the default table: ~10-30 s per report on 2 cores); label "slow".
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "chromium_check.h"
#include "core/paths.h"
#include "support/cli.h"
#include "support/temp_dir.h"

namespace {

namespace fs = std::filesystem;

TEST(ReportDefaultTable, ReportsForBothMeasuredSetsRenderInChromium) {
    const std::string shared = skinspace::testing::root() + "/../shared/data/measured/";
    const std::string vrhel = shared + "iset_vrhel_skin.csv", hyspex = shared + "iset_hyspex_faces_cheek.csv";
    if (!fs::exists(vrhel) || !fs::exists(hyspex)) GTEST_SKIP() << "measured spectra not found in " << shared;
    if (!fs::exists(skinspace::default_table_path())) GTEST_SKIP() << "no " << skinspace::default_table_path();
    const std::string chromium = skinspace::testing::find_chromium();
    skinspace::testing::TempDir dir;
    std::vector<std::string> pages;
    for (const std::string kind : {"gamut", "similarity", "metamerism"}) {
        const std::string html = dir.file(kind + ".html");
        const auto r = skinspace::testing::run_cli(
            "report " + kind + " --spectra '" + vrhel + "' '" + hyspex + "' -o '" + html + "'", dir.path().string());
        ASSERT_EQ(r.exit_code, 0) << kind << ": " << r.err;
        const auto j = nlohmann::json::parse(skinspace::testing::slurp(dir.file(kind + ".json")));
        ASSERT_EQ(j["sets"].size(), 2u) << kind;
        EXPECT_EQ(j["sets"][0]["count"].get<size_t>(), 26u) << kind;
        EXPECT_EQ(j["sets"][1]["count"].get<size_t>(), 69u) << kind;
        std::printf("%s: compute %.1f s\n", kind.c_str(), j["timing_s"]["compute"].get<double>());
        pages.push_back(html);
    }
    if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (Debian package chromium, see tools/setup.sh)";
    const auto checks = skinspace::testing::check_images_in_chromium(chromium, pages, dir.path().string());
    for (size_t k = 0; k < pages.size(); ++k) {
        EXPECT_GE(checks[k].total, 3) << pages[k] << ": " << checks[k].dom_tail;
        EXPECT_EQ(checks[k].decoded, checks[k].total) << pages[k] << ": not every figure decoded";
    }
}

}  // namespace
