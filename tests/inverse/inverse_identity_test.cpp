// inverse_identity(): every option that changes a result changes the identity that RGB caches
// record, so a cache solved under other options is rebuilt, never reused.
#include <gtest/gtest.h>

#include <functional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "inverse/inverse_map.h"

namespace skinspace {
namespace {

using Mutation = std::pair<std::string, std::function<void(InverseOptions&)>>;

// One change of every field of InverseOptions, FitPrior and PosteriorOptions.
std::vector<Mutation> mutations() {
    return {
        {"knn_space", [](InverseOptions& o) { o.knn_space = KnnSpace::lab; }},
        {"k", [](InverseOptions& o) { o.k += 1; }},
        {"occlusion_levels", [](InverseOptions& o) { o.occlusion_levels.back() = 0.25; }},
        {"occlusion_levels.size", [](InverseOptions& o) { o.occlusion_levels.push_back(0.2); }},
        {"prior.center_value", [](InverseOptions& o) { o.prior.center_value[2] *= 1.1; }},
        {"prior.weight", [](InverseOptions& o) { o.prior.weight[4] *= 1.1; }},
        {"prior.occlusion_weight", [](InverseOptions& o) { o.prior.occlusion_weight *= 1.1; }},
        {"prior.occlusion_center", [](InverseOptions& o) { o.prior.occlusion_center = 0.7; }},
        {"prior.min_occlusion", [](InverseOptions& o) { o.prior.min_occlusion *= 2; }},
        {"prior.fit_occlusion", [](InverseOptions& o) { o.prior.fit_occlusion = !o.prior.fit_occlusion; }},
        {"prior.staged", [](InverseOptions& o) { o.prior.staged = !o.prior.staged; }},
        {"prior.stage_two_de76", [](InverseOptions& o) { o.prior.stage_two_de76 += 0.5; }},
        {"prior.typical_min", [](InverseOptions& o) { o.prior.typical_min[0] *= 2; }},
        {"prior.typical_max", [](InverseOptions& o) { o.prior.typical_max[3] = 0.95; }},
        {"prior.typical_min_occlusion", [](InverseOptions& o) { o.prior.typical_min_occlusion *= 2; }},
        {"prior.outside_weight", [](InverseOptions& o) { o.prior.outside_weight *= 2; }},
        {"prior.closure_de76", [](InverseOptions& o) { o.prior.closure_de76 *= 2; }},
        {"prior.closure_prior_scale", [](InverseOptions& o) { o.prior.closure_prior_scale = 1; }},
        {"max_iterations", [](InverseOptions& o) { o.max_iterations += 1; }},
        {"in_gamut_de00", [](InverseOptions& o) { o.in_gamut_de00 *= 2; }},
        {"fallback_de00", [](InverseOptions& o) { o.fallback_de00 *= 2; }},
        {"uncertainty", [](InverseOptions& o) { o.uncertainty = !o.uncertainty; }},
        {"uncertainty_de00", [](InverseOptions& o) { o.uncertainty_de00 *= 2; }},
        {"posterior.enabled", [](InverseOptions& o) { o.posterior.enabled = !o.posterior.enabled; }},
        {"posterior.samples", [](InverseOptions& o) { o.posterior.samples *= 2; }},
        {"posterior.seed", [](InverseOptions& o) { o.posterior.seed += 1; }},
        {"posterior.occlusion_min", [](InverseOptions& o) { o.posterior.occlusion_min = 0.4; }},
        {"posterior.unoccluded_fraction", [](InverseOptions& o) { o.posterior.unoccluded_fraction = 0.7; }},
        {"posterior.chroma_cells", [](InverseOptions& o) { o.posterior.chroma_cells *= 2; }},
        {"posterior.brightness_cells", [](InverseOptions& o) { o.posterior.brightness_cells *= 2; }},
        {"posterior.blur_cells", [](InverseOptions& o) { o.posterior.blur_cells *= 2; }},
        {"posterior.min_weight", [](InverseOptions& o) { o.posterior.min_weight *= 2; }},
        {"anchor_weight", [](InverseOptions& o) { o.anchor_weight[1] *= 2; }},
        {"anchor_occlusion_weight", [](InverseOptions& o) { o.anchor_occlusion_weight *= 2; }},
        {"prior_source", [](InverseOptions& o) { o.prior_source = PriorSource::typical; }},
        {"unoccluded_override", [](InverseOptions& o) { o.unoccluded_override = 0.3; }},
    };
}

TEST(InverseIdentity, EveryOptionChangesTheIdentity) {
    const uint64_t base = inverse_identity(InverseOptions{});
    EXPECT_EQ(base, inverse_identity(InverseOptions{})) << "a pure function of the options";
    std::set<uint64_t> seen{base};
    for (const auto& [name, mutate] : mutations()) {
        InverseOptions o;
        mutate(o);
        const uint64_t id = inverse_identity(o);
        EXPECT_NE(id, base) << name << " does not change the inverse identity";
        EXPECT_TRUE(seen.insert(id).second) << name << " collides with another option's identity";
    }
}

// A field added to the options changes these sizes: add it to inverse_identity() and to
// mutations() above, then update the sizes (x86-64, libstdc++).
constexpr size_t kFitPriorBytes = 232, kPosteriorOptionsBytes = 56, kInverseOptionsBytes = 424;

TEST(InverseIdentity, TheOptionStructsHaveNoFieldTheTestDoesNotKnow) {
    EXPECT_EQ(sizeof(FitPrior), kFitPriorBytes) << "FitPrior changed: see the comment above";
    EXPECT_EQ(sizeof(PosteriorOptions), kPosteriorOptionsBytes) << "PosteriorOptions changed: see the comment above";
    EXPECT_EQ(sizeof(InverseOptions), kInverseOptionsBytes) << "InverseOptions changed: see the comment above";
}

}  // namespace
}  // namespace skinspace
