// The cache inverter's memo of results by colour (color_memo.h): repeated colours, in one batch
// or across batches, get exactly what the per-colour path gives, the per-pixel counts stay
// right, and the memo's bound and its switch-off hold.
#include "inverse/color_memo.h"

#include <cstring>
#include <gtest/gtest.h>
#include <random>
#include <vector>

#include "inverse/cache_batch.h"
#include "inverse/cache_fixture.h"
#include "inverse/inverter.h"

namespace skinspace {
namespace {

using testing::test_cache;
using testing::test_inverse;

// n colours drawn with repeats from a pool of `distinct` occluded typical-skin colours (plus
// one off-lattice colour, a miss), as a texture repeats its colours.
std::vector<float> colours_with_repeats(int n, int distinct, uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::vector<float> pool(3 * size_t(distinct));
    for (int i = 0; i < distinct; ++i) {
        const Eigen::Vector3d c = test_inverse().forward().color(testing::random_typical(rng)).rgb_linear;
        for (int k = 0; k < 3; ++k) pool[3 * size_t(i) + size_t(k)] = float(0.8 * c[k]);
    }
    pool[0] = 50.0f;  // far above the lattice: a miss
    std::vector<float> rgb(3 * size_t(n));
    std::uniform_int_distribution<int> pick(0, distinct - 1);
    for (int i = 0; i < n; ++i) {
        const int p = pick(rng);
        std::copy(&pool[3 * size_t(p)], &pool[3 * size_t(p)] + 3, &rgb[3 * size_t(i)]);
    }
    return rgb;
}

void expect_bitwise_equal(const InverseResult& a, const InverseResult& b, size_t i) {
    EXPECT_EQ(std::memcmp(&a.params, &b.params, sizeof a.params), 0) << i;
    EXPECT_EQ(a.occlusion, b.occlusion) << i;
    EXPECT_EQ(a.residual_de00, b.residual_de00) << i;
    EXPECT_EQ(a.in_gamut, b.in_gamut) << i;
    EXPECT_EQ(a.uncertainty, b.uncertainty) << i;
}

TEST(ColorMemo, RepeatedColoursGetThePerColourResultAndPerPixelCounts) {
    const int n = 400, distinct = 40;
    const std::vector<float> rgb = colours_with_repeats(n, distinct, 5);
    // Reference: each pixel alone through the batch path without a memo (refine = always:
    // every colour goes to the fit, the path whose cost the memo saves).
    std::vector<InverseResult> ref(n);
    InverterStats ref_stats;
    for (int i = 0; i < n; ++i)
        invert_with_cache(test_inverse(), test_cache(), CacheRefine::always, &rgb[3 * size_t(i)], 1, &ref[size_t(i)],
                          kRefineAboveDe00, &ref_stats);

    InverterSetup setup;
    setup.method = InverseMethod::cache;
    setup.refine = CacheRefine::always;
    auto forward = std::make_shared<const ForwardMap>(testing::maps_table());
    auto inverse = std::make_shared<const InverseMap>(forward);
    auto cache = std::shared_ptr<const RgbCache>(&test_cache(), [](const RgbCache*) {});
    const auto inverter = make_inverter(setup, {forward, inverse, cache});
    // Two batches: the second's colours all come from the first (the same pool).
    std::vector<InverseResult> got(n);
    InverterStats s1, s2;
    inverter->invert(rgb.data(), n / 2, got.data(), &s1);
    inverter->invert(rgb.data() + 3 * (n / 2), n - n / 2, got.data() + n / 2, &s2);
    for (size_t i = 0; i < size_t(n); ++i) expect_bitwise_equal(got[i], ref[i], i);
    // Per-pixel counts as without the memo; each distinct colour inverted once in all.
    EXPECT_EQ(s1.colors + s2.colors, ref_stats.colors);
    EXPECT_EQ(s1.taken + s2.taken, ref_stats.taken);
    EXPECT_EQ(s1.misses + s2.misses, ref_stats.misses);
    EXPECT_GT(ref_stats.misses, 0u);
    EXPECT_LE(s1.inverted_distinct + s2.inverted_distinct, size_t(distinct));
    EXPECT_EQ(s2.inverted_distinct, 0u);
}

TEST(ColorMemo, KeepsAtMostItsBoundAndSwitchesOffWhenNothingRepeats) {
    const std::vector<float> rgb = {0.1f, 0.2f, 0.3f, 0.2f, 0.2f, 0.2f, 0.3f, 0.2f, 0.1f};
    std::vector<InverseResult> res(3);
    res[1].occlusion = 0.5;
    const uint8_t outc[3] = {kCacheOutcomeTaken, kCacheOutcomeRefined, kCacheOutcomeMissed};
    ColorMemo memo(2);
    memo.insert_batch(rgb.data(), 3, res.data(), outc);
    EXPECT_EQ(memo.size(), 2u);  // the bound
    uint32_t slot[3];
    memo.find_batch(rgb.data(), 3, slot);
    EXPECT_NE(slot[0], ColorMemo::kNone);
    EXPECT_NE(slot[1], ColorMemo::kNone);
    EXPECT_EQ(slot[2], ColorMemo::kNone);
    InverseResult out[3];
    uint8_t oc[3] = {9, 9, 9};
    memo.gather_batch(slot, 3, out, oc);
    EXPECT_EQ(out[1].occlusion, 0.5);
    EXPECT_EQ(oc[1], kCacheOutcomeRefined);
    EXPECT_EQ(oc[2], 9);  // not found: untouched

    // Half reused keeps it on; under half over the probe switches it off, and then it finds nothing.
    ColorMemo keep;
    keep.account(ColorMemo::kProbeLookups, ColorMemo::kProbeLookups / 2);
    EXPECT_TRUE(keep.enabled());
    ColorMemo off;
    off.insert_batch(rgb.data(), 3, res.data(), outc);
    off.account(ColorMemo::kProbeLookups, ColorMemo::kProbeLookups / 2 - 1);
    EXPECT_FALSE(off.enabled());
    off.find_batch(rgb.data(), 3, slot);
    for (uint32_t s : slot) EXPECT_EQ(s, ColorMemo::kNone);
}

TEST(ColorMemo, GrowsPastItsFirstTableAndFindsEveryColour) {
    const size_t n = 20000;  // > the 4096-position first table: several rehashes
    std::vector<float> rgb(3 * n);
    for (size_t i = 0; i < n; ++i) {
        rgb[3 * i] = float(i + 1);
        rgb[3 * i + 1] = 0.5f;
        rgb[3 * i + 2] = 0.25f;
    }
    std::vector<InverseResult> res(n);
    for (size_t i = 0; i < n; ++i) res[i].occlusion = double(i);
    std::vector<uint8_t> outc(n, kCacheOutcomeTaken);
    ColorMemo memo;
    memo.insert_batch(rgb.data(), n, res.data(), outc.data());
    std::vector<uint32_t> slot(n);
    memo.find_batch(rgb.data(), n, slot.data());
    std::vector<InverseResult> out(n);
    std::vector<uint8_t> oc(n);
    memo.gather_batch(slot.data(), n, out.data(), oc.data());
    for (size_t i = 0; i < n; ++i) ASSERT_EQ(out[i].occlusion, double(i)) << i;
}

}  // namespace
}  // namespace skinspace
