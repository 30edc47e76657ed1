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
// (256 px face, 32^3 cache without continuation; the CLI's 64^3 cache does better) on the
// shipped table: since issue 14 the calibrated model, whose skin prior the face is drawn from
// (demo_face.h): melanin 0.00086, eumelanin 0.0013, blood 0.00066, oxygenation 0.019 (the face's
// oxygenation now spans 0.22-0.83, twice the typical box's 0.6-0.9), thickness 7.0 um, occlusion
// 0.010. (On the paper's table and the typical face: 0.0035, 0.0032, 0.00089, 0.0085, 10.0 um,
// 0.064.) Occlusion and thickness are the weakly identifiable ones (issue 4 notes); these
// bounds catch regressions, not targets.
constexpr double kMedianAbsBound[6] = {0.0013, 0.002, 0.001, 0.029, 10.5, 0.015};

TEST(Demo, RecoversEveryMapWithinBoundsOnTheDefaultTable) {
    testing::TempDir dir;
    const auto forward = std::make_shared<const ForwardMap>(load_map_table(default_table_path()));
    const auto inverse = std::make_shared<const InverseMap>(forward);
    RgbCacheOptions co;
    co.resolution = 32;
    co.continuation_passes = 0;
    // Nor its consistency passes: at 32^3 they move the corners of more, larger untrusted cells
    // off the prior's choice, which this face is drawn from (oxygenation median |err| 0.019 ->
    // 0.058). At the CLI's 64^3 the shipped cache with them recovers this face about as well
    // (`skinspace demo`, 1024 px: oxygenation 0.027 -> 0.023, occlusion 0.021 -> 0.018, blood
    // 0.00037 -> 0.00046, closure median 0.0215 -> 0.0205).
    co.consistency_passes = 0;
    const auto cache = std::make_shared<const RgbCache>(RgbCache::build(*inverse, co));
    DemoOptions o;
    o.width = o.height = 256;
    o.out_dir = dir.file("demo");
    o.progress = false;
    InverterSetup setup;
    setup.method = InverseMethod::cache;
    const DemoReport r = run_demo(*make_inverter(setup, {forward, inverse, cache}), o);
    std::printf("%s", format_demo_report(r).c_str());
    EXPECT_EQ(r.invert.inverted, 256u * 256u);
    EXPECT_LE(r.closure_median_de00, kDemoClosureMedianDe00);
    ASSERT_EQ(r.errors.size(), 6u);
    for (int d = 0; d < 6; ++d) EXPECT_LE(r.errors[size_t(d)].median_abs, kMedianAbsBound[d]) << r.errors[size_t(d)].name;
}

}  // namespace
}  // namespace skinspace
