// The demo on the shipped default table: closure and per-map recovery bounds.
#include <gtest/gtest.h>

#include "core/paths.h"
#include "image/demo.h"
#include "inverse/maps_csv.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

// The figure for the demo.
constexpr double kDemoClosureMedianDe00 = 0.1;
// Regression bounds on the recovery errors (median |err|), about 1.5x what this test measured
// when written (256 px face, 32^3 cache without continuation; the CLI's 64^3 cache does
// better): melanin 0.0067, eumelanin 0.012, blood 0.0015, oxygenation 0.013, thickness 14 um,
// occlusion 0.11. Occlusion and thickness are the weakly identifiable ones (issue 4 notes:
// the prior splits melanin from occlusion); these bounds catch regressions, not targets.
constexpr double kMedianAbsBound[6] = {0.010, 0.018, 0.0025, 0.02, 21, 0.17};

TEST(Demo, RecoversEveryMapWithinBoundsOnTheDefaultTable) {
    testing::TempDir dir;
    InverseMap inverse(std::make_shared<const ForwardMap>(load_map_table(default_table_path())));
    RgbCacheOptions co;
    co.resolution = 32;
    co.continuation_passes = 0;
    const RgbCache cache = RgbCache::build(inverse, co);
    DemoOptions o;
    o.width = o.height = 256;
    o.out_dir = dir.file("demo");
    o.progress = false;
    const DemoReport r = run_demo(inverse, &cache, o);
    std::printf("%s", format_demo_report(r).c_str());
    EXPECT_EQ(r.invert.inverted, 256u * 256u);
    EXPECT_LE(r.closure_median_de00, kDemoClosureMedianDe00);
    ASSERT_EQ(r.errors.size(), 6u);
    for (int d = 0; d < 6; ++d) EXPECT_LE(r.errors[size_t(d)].median_abs, kMedianAbsBound[d]) << r.errors[size_t(d)].name;
}

}  // namespace
}  // namespace skinspace
