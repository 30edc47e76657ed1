// The prior's source (inverse_map.h): a table carrying a skin prior makes the inverse choose
// within each colour's family of solutions by it, without giving up the colour; `typical` and
// tables without one keep MODEL.md's typical box.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "config/skin_prior.h"
#include "forward/maps_fixture.h"
#include "inverse/inverse_map.h"

namespace skinspace {
namespace {

// A box far from the typical one (eumelanin 0.70-0.78, o half at 1): the test's tones live here.
SkinPrior test_prior() {
    SkinPrior p;
    p.min = {0.005, 0.05, 0.005, 0.3, 60};
    p.max = {0.43, 0.25, 0.05, 0.7, 140};
    p.center = {0.05, 0.15, 0.015, 0.5, 100};
    p.occlusion_min = 0.75;
    p.occlusion_center = 0.87;
    p.unoccluded_fraction = 0;
    p.source = "prior_source_test";
    return p;
}

std::shared_ptr<const ForwardMap> forward_with_prior(bool with_prior) {
    SkinTable t = *testing::maps_table();
    if (with_prior) t.provenance.model_toml += "\n" + skin_prior_toml(test_prior());
    return std::make_shared<const ForwardMap>(std::make_shared<const SkinTable>(std::move(t)));
}

TEST(PriorSource, NamesParseAndUnknownOnesListTheChoices) {
    EXPECT_EQ(parse_prior_source("table"), PriorSource::table);
    EXPECT_EQ(parse_prior_source("typical"), PriorSource::typical);
    EXPECT_STREQ(prior_source_name(PriorSource::typical), "typical");
    try {
        parse_prior_source("measured");
        FAIL();
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("table"), std::string::npos);
        EXPECT_NE(std::string(e.what()).find("typical"), std::string::npos);
    }
}

TEST(PriorSource, TheTablesPriorReplacesTheBoxAndTypicalKeepsIt) {
    const auto f = forward_with_prior(true);
    const SkinPrior p = test_prior();
    const InverseOptions table = resolve_prior(f->table(), InverseOptions{});
    EXPECT_EQ(table.prior.typical_min, p.min);
    EXPECT_EQ(table.prior.typical_max, p.max);
    EXPECT_EQ(table.prior.center_value, p.center);
    EXPECT_EQ(table.prior.occlusion_center, p.occlusion_center);
    EXPECT_EQ(table.posterior.occlusion_min, p.occlusion_min);
    EXPECT_EQ(table.posterior.unoccluded_fraction, p.unoccluded_fraction);
    InverseOptions typical;
    typical.prior_source = PriorSource::typical;
    EXPECT_EQ(resolve_prior(f->table(), typical).prior.typical_min, FitPrior{}.typical_min);
    EXPECT_NE(inverse_identity(resolve_prior(f->table(), typical)), inverse_identity(table));
    // An explicit P(o = 1) wins over the table's.
    InverseOptions over;
    over.unoccluded_override = 0.3;
    EXPECT_EQ(resolve_prior(f->table(), over).posterior.unoccluded_fraction, 0.3);
    EXPECT_EQ(resolve_prior(f->table(), over).prior.typical_min, p.min);
}

TEST(PriorSource, WithoutASkinPriorTableAndTypicalAreTheSameInverse) {
    const auto f = forward_with_prior(false);
    InverseOptions typical;
    typical.prior_source = PriorSource::typical;
    const InverseMap a(f), b(f, typical);
    EXPECT_EQ(a.identity(), b.identity()) << "same prior, same identity: a cache serves both";
    EXPECT_EQ(a.options().prior.typical_min, FitPrior{}.typical_min);
}

// Tones drawn inside the skin prior's box, o ~ U[0.8, 1]: with the table's prior the inverse
// recovers eumelanin ratio and occlusion far better than with the typical box, and both close
// on the colour (the prior chooses within the family, never against the colour).
TEST(PriorSource, TonesOfThePriorsBoxAreRecoveredByItAndBothPriorsClose) {
    const auto f = forward_with_prior(true);
    InverseOptions typical;
    typical.prior_source = PriorSource::typical;
    const InverseMap by_table(f), by_typical(f, typical);
    const SkinPrior p = test_prior();
    std::mt19937_64 rng(2027);
    std::uniform_real_distribution<double> U(0, 1);
    std::vector<double> eu_table, eu_typical, o_table, o_typical, res_table, res_typical;
    constexpr int kTones = 120;
    for (int i = 0; i < kTones; ++i) {
        SkinParams s;
        s.melanin = p.min[0] + (0.15 - p.min[0]) * U(rng);
        s.eumelanin_ratio = p.min[1] + (p.max[1] - p.min[1]) * U(rng);
        s.blood = p.min[2] + (p.max[2] - p.min[2]) * U(rng);
        s.oxygenation = p.min[3] + (p.max[3] - p.min[3]) * U(rng);
        s.thickness_um = p.min[4] + (p.max[4] - p.min[4]) * U(rng);
        const double o = 0.8 + 0.2 * U(rng);
        const Eigen::Vector3d rgb = o * f->color(s).rgb_linear;
        const InverseResult a = by_table.invert(rgb), b = by_typical.invert(rgb);
        eu_table.push_back(std::abs(a.params.eumelanin_ratio - s.eumelanin_ratio));
        eu_typical.push_back(std::abs(b.params.eumelanin_ratio - s.eumelanin_ratio));
        o_table.push_back(std::abs(a.occlusion - o));
        o_typical.push_back(std::abs(b.occlusion - o));
        res_table.push_back(a.residual_de00);
        res_typical.push_back(b.residual_de00);
    }
    auto median = [](std::vector<double> v) {
        std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
        return v[v.size() / 2];
    };
    std::printf("median |eumelanin error| table prior %.4f, typical %.4f; |o error| %.4f, %.4f\n", median(eu_table),
                median(eu_typical), median(o_table), median(o_typical));
    // The typical box sits at eumelanin 0.70-0.78, 0.45-0.73 away from these tones; the
    // table's prior covers them: its median error must be a fraction of the typical one's.
    EXPECT_LT(median(eu_table), 0.5 * median(eu_typical));
    EXPECT_LT(median(eu_table), 0.1);
    EXPECT_LT(median(o_table), median(o_typical));
    // Closure: both priors match the colour (the tiny table's interpolation floor, as in
    // inverse_closure_test's 0.05 dE00 p99 there).
    std::sort(res_table.begin(), res_table.end());
    std::sort(res_typical.begin(), res_typical.end());
    EXPECT_LT(res_table[size_t(0.95 * kTones)], 0.05);
    EXPECT_LT(res_typical[size_t(0.95 * kTones)], 0.05);
}

}  // namespace
}  // namespace skinspace
