// [skin_prior] of a model TOML (config/skin_prior.h): read, validated, written back.
#include "config/skin_prior.h"

#include <fstream>
#include <gtest/gtest.h>
#include <sstream>

#include "config/model_config.h"
#include "support/temp_dir.h"

namespace skinspace {
namespace {

std::string file_text(const std::string& path) {
    std::ifstream f(path);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

const char* kSection =
    "[skin_prior]\nsource = \"test\"\nmin = [0.005, 0.001, 0.005, 0.2, 80]\nmax = [0.43, 0.05, 0.03, 0.85, 150]\n"
    "center = [0.03, 0.002, 0.014, 0.6, 110]\nocclusion_min = 0.78\nocclusion_center = 0.86\nunoccluded_fraction = 0\n";

TEST(SkinPrior, AModelWithoutTheSectionHasNone) {
    const ModelConfig m = load_model_config(testing::root() + "/config/model.toml");
    EXPECT_FALSE(m.skin_prior.has_value());
    EXPECT_FALSE(skin_prior_of_model_text(m.source_text, "model.toml").has_value());
}

TEST(SkinPrior, TheSectionIsReadWithEveryValue) {
    const std::string text = file_text(testing::root() + "/config/model.toml") + "\n" + kSection;
    const ModelConfig m = parse_model_config(text, "variant.toml", testing::root() + "/config");
    ASSERT_TRUE(m.skin_prior.has_value());
    const SkinPrior& p = *m.skin_prior;
    EXPECT_EQ(p.source, "test");
    EXPECT_DOUBLE_EQ(p.min[1], 0.001);
    EXPECT_DOUBLE_EQ(p.max[4], 150);
    EXPECT_DOUBLE_EQ(p.center[3], 0.6);
    EXPECT_DOUBLE_EQ(p.occlusion_min, 0.78);
    EXPECT_DOUBLE_EQ(p.occlusion_center, 0.86);
    EXPECT_DOUBLE_EQ(p.unoccluded_fraction, 0);
    // From the stored text alone (a table's provenance), with no table file at hand.
    const auto q = skin_prior_of_model_text(text, "stored");
    ASSERT_TRUE(q.has_value());
    EXPECT_EQ(q->center, p.center);
}

TEST(SkinPrior, WrittenTextReadsBackToTheSamePrior) {
    const auto p = skin_prior_of_model_text(kSection, "a");
    ASSERT_TRUE(p.has_value());
    const auto q = skin_prior_of_model_text(skin_prior_toml(*p), "b");
    ASSERT_TRUE(q.has_value());
    EXPECT_EQ(q->min, p->min);
    EXPECT_EQ(q->max, p->max);
    EXPECT_EQ(q->center, p->center);
    EXPECT_EQ(q->occlusion_min, p->occlusion_min);
    EXPECT_EQ(q->source, p->source);
}

TEST(SkinPrior, BadSectionsAreRefusedNamingTheKey) {
    auto refused = [](const std::string& from, const std::string& to, const std::string& part) {
        std::string text = kSection;
        const size_t at = text.find(from);
        ASSERT_NE(at, std::string::npos) << from;
        text.replace(at, from.size(), to);
        try {
            skin_prior_of_model_text(text, "bad.toml");
            ADD_FAILURE() << "accepted: " << to;
        } catch (const std::runtime_error& e) {
            EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
        }
    };
    refused("min = [0.005, 0.001, 0.005, 0.2, 80]", "min = [0.005, 0.001, 0.005, 0.2]", "give 5");
    refused("center = [0.03, 0.002", "center = [0.03, 0.2", "outside its box");
    refused("max = [0.43, 0.05", "max = [0.43, 0.0005", "must exceed min");
    refused("occlusion_center = 0.86", "occlusion_center = 0.5", "skin_prior.occlusion_center");
    refused("unoccluded_fraction = 0", "unoccluded_fraction = 1", "skin_prior.unoccluded_fraction");
    refused("min = [0.005, 0.001, 0.005, 0.2, 80]", "min = [0.005, 1.5, 0.005, 0.2, 80]", "eumelanin_ratio");
}

}  // namespace
}  // namespace skinspace
