// `info` names the model a table was baked from by its stored model text.
#include <fstream>
#include <gtest/gtest.h>
#include <sstream>

#include "support/temp_dir.h"
#include "table/table_info.h"

namespace skinspace {
namespace {

std::string shipped(const std::string& name) {
    std::ifstream in(testing::root() + "/config/" + name, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

TEST(ModelIdentity, ShippedConfigsAreNamedAndAnyOtherTextIsCustom) {
    const std::string paper = shipped("model.toml"), calibrated = shipped("model_calibrated.toml");
    ASSERT_FALSE(paper.empty());
    ASSERT_FALSE(calibrated.empty());
    EXPECT_EQ(identify_model(paper).name, "paper");
    EXPECT_EQ(identify_model(calibrated).name, "calibrated");
    EXPECT_NE(identify_model(calibrated).description.find("config/model_calibrated.toml"), std::string::npos);
    // One changed byte (a comment) is another model text: named custom, with its own digest.
    const ModelIdentity edited = identify_model(paper + "# edited\n");
    EXPECT_EQ(edited.name, "custom");
    EXPECT_NE(edited.digest_hex, identify_model(paper).digest_hex);
    EXPECT_EQ(identify_model(paper + "# edited\n").digest_hex, edited.digest_hex);  // same text, same digest
    EXPECT_EQ(identify_model("").name, "custom");
    EXPECT_NE(identify_model("").description.find("stores no model text"), std::string::npos);
}

}  // namespace
}  // namespace skinspace
