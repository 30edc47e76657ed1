// `skinspace report` end to end on the small fixture table (report_fixture.h):
// HTML + JSON written, every figure decodes in headless Chromium, and the errors (bad CSV, a
// set outside 380-780 nm, no matplotlib) are clear and leave no output behind.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "chromium_check.h"
#include "core/paths.h"
#include "report_fixture.h"
#include "report_test_case.h"
#include "support/cli.h"
#include "support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using skinspace::testing::run_cli;

std::string quoted(const std::string& s) { return "'" + s + "'"; }

// The hand-made case (3 spectra: full table grid, 400-700 nm with a gap, an out-of-gamut blue).
// The measured example sets of ../shared are rendered by the slow test on the default table
// (report_default_slowtest.cpp); here they would only add rendering time.
std::string spectra_args(const skinspace::testing::TempDir& dir) {
    return " --spectra " +
           quoted(skinspace::testing::make_hand_case(*skinspace::testing::report_fixture().table, dir.file("hand.csv")).path);
}

TEST(ReportCli, EachKindWritesJsonAndHtmlWhoseImagesAllDecode) {
    const std::string chromium = skinspace::testing::find_chromium();
    skinspace::testing::TempDir dir;
    const std::string table = skinspace::testing::report_fixture().path;
    const std::string spectra = spectra_args(dir);
    std::vector<std::string> pages;
    std::vector<size_t> image_counts;
    for (const std::string kind : {"gamut", "similarity", "metamerism"}) {
        const std::string html = dir.file(kind + ".html");
        const auto r = run_cli("report " + kind + " --table " + quoted(table) + spectra + " -o " + quoted(html), dir.path().string());
        ASSERT_EQ(r.exit_code, 0) << kind << ": " << r.err;
        ASSERT_TRUE(fs::exists(html)) << kind;
        const std::string json_path = dir.file(kind + ".json");
        ASSERT_TRUE(fs::exists(json_path)) << kind;
        const nlohmann::json j = nlohmann::json::parse(skinspace::testing::slurp(json_path));
        EXPECT_EQ(j["kind"].get<std::string>(), kind);
        const std::string page = skinspace::testing::slurp(html);
        EXPECT_EQ(page.find("src=\"http"), std::string::npos) << "the page must not load anything from the network";
        size_t images = 0;
        for (size_t at = page.find("<img"); at != std::string::npos; at = page.find("<img", at + 1)) ++images;
        EXPECT_GE(images, 2u) << kind;
        pages.push_back(html);
        image_counts.push_back(images);
    }
    if (chromium.empty())
        GTEST_SKIP() << "chromium is not installed (Debian package chromium, installed by tools/setup.sh): "
                        "reports were written but not loaded in a browser";
    const auto checks = skinspace::testing::check_images_in_chromium(chromium, pages, dir.path().string());
    for (size_t k = 0; k < pages.size(); ++k) {
        EXPECT_EQ(checks[k].total, int(image_counts[k])) << pages[k] << ": " << checks[k].dom_tail;
        EXPECT_EQ(checks[k].decoded, checks[k].total) << pages[k] << ": not every figure decoded";
    }
}

TEST(ReportCli, BadCsvFailsWithFileLineColumnAndWritesNothing) {
    skinspace::testing::TempDir dir;
    const std::string bad = dir.file("bad.csv");
    std::ofstream(bad) << "wavelength_nm,a\n500,0.1\n600,abc\n";
    const std::string html = dir.file("r.html");
    // The table is never opened: inputs are checked first.
    const auto r = run_cli("report gamut --table " + quoted(dir.file("unused.h5")) + " --spectra " +
                               quoted(bad) + " -o " + quoted(html), dir.path().string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("skinspace: error: " + bad + ":3:2:"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(html));
    EXPECT_FALSE(fs::exists(dir.file("r.json")));
}

TEST(ReportCli, SetOutsideTheColorimetricRangeIsAnErrorThatSaysSo) {
    skinspace::testing::TempDir dir;
    const std::string nir = dir.file("nir.csv");
    std::ofstream(nir) << "wavelength_nm,a\n800,0.3\n900,0.35\n";
    const auto r = run_cli("report similarity --table " + quoted(dir.file("unused.h5")) + " --spectra " +
                               quoted(nir) + " -o " + quoted(dir.file("r.html")), dir.path().string());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("entirely outside 380-780 nm"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir.file("r.json")));
}

TEST(ReportCli, MissingMatplotlibNamesThePackage) {
    skinspace::testing::TempDir dir;
    const std::string env = "SKINSPACE_PYTHON=" + dir.file("no_such_python") + " ";
    const std::string cmd = env + "'" + skinspace::testing::cli_path() + "' report gamut --table " +
                            quoted(dir.file("unused.h5")) + " -o " + quoted(dir.file("t.html")) +
                            " 2> " + quoted(dir.file("err.txt"));
    EXPECT_NE(std::system(cmd.c_str()), 0);
    const std::string err = skinspace::testing::slurp(dir.file("err.txt"));
    EXPECT_NE(err.find("python3-matplotlib"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(dir.file("t.json")));
}

TEST(ReportCli, SimilarityWithoutSpectraIsAnError) {
    skinspace::testing::TempDir dir;
    const auto r = run_cli("report similarity -o " + quoted(dir.file("r.html")), dir.path().string());
    EXPECT_EQ(r.exit_code, 2);  // the command line alone is wrong: a usage error
    EXPECT_NE(r.err.find("--spectra"), std::string::npos) << r.err;
}

}  // namespace
