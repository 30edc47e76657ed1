#include "config/model_config.h"

#include <fstream>
#include <gtest/gtest.h>
#include <sstream>

#include "support/temp_dir.h"

namespace skinspace {
namespace {

std::string shipped_text() {
    std::ifstream f(testing::root() + "/config/model.toml");
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

ModelConfig parse_variant(const std::string& text) {
    return parse_model_config(text, "variant.toml", testing::root() + "/config");
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
    size_t p = s.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    if (p != std::string::npos) s.replace(p, from.size(), to);
    return s;
}

void expect_error(const std::string& text, const std::vector<std::string>& parts) {
    try {
        parse_variant(text);
        FAIL() << "accepted a bad config";
    } catch (const std::runtime_error& e) {
        std::string m = e.what();
        for (auto& p : parts) EXPECT_NE(m.find(p), std::string::npos) << "'" << p << "' not in: " << m;
    }
}

TEST(ModelConfig, ShippedFileHoldsMODELmdConstants) {
    ModelConfig m = load_model_config(testing::root() + "/config/model.toml");
    EXPECT_DOUBLE_EQ(m.eumelanin.coefficient_per_cm, 6.6e11);
    EXPECT_DOUBLE_EQ(m.eumelanin.exponent, -3.33);
    EXPECT_DOUBLE_EQ(m.pheomelanin.coefficient_per_cm, 2.9e15);
    EXPECT_DOUBLE_EQ(m.pheomelanin.exponent, -4.75);
    EXPECT_DOUBLE_EQ(m.baseline.coefficient_per_cm, 7.84e8);
    EXPECT_DOUBLE_EQ(m.baseline.exponent, -3.255);
    EXPECT_DOUBLE_EQ(m.hemoglobin_g_per_l, 150);
    EXPECT_DOUBLE_EQ(m.hemoglobin_g_per_mol, 64500);
    EXPECT_DOUBLE_EQ(m.bilirubin_g_per_l, 0.05);
    EXPECT_DOUBLE_EQ(m.bilirubin_g_per_mol, 585);
    EXPECT_DOUBLE_EQ(m.carotene_g_per_mol, 537);
    EXPECT_DOUBLE_EQ(m.carotene_epi_g_per_l, 2.1e-4);
    EXPECT_DOUBLE_EQ(m.carotene_derm_g_per_l, 7.0e-5);
    EXPECT_TRUE(m.water_enabled);
    EXPECT_DOUBLE_EQ(m.water_volume_fraction, 0.7);
    EXPECT_DOUBLE_EQ(m.mu_s_reduced_ref_per_cm, 36.4);
    EXPECT_DOUBLE_EQ(m.g_intercept, 0.62);
    EXPECT_DOUBLE_EQ(m.g_slope_per_nm, 0.29e-3);
    EXPECT_DOUBLE_EQ(m.refractive_index, 1.4);
    EXPECT_EQ(m.exit, ExitBoundary::IndexMatched);
    EXPECT_DOUBLE_EQ(m.thickness_um.min, 10);
    EXPECT_DOUBLE_EQ(m.thickness_um.max, 350);
    EXPECT_DOUBLE_EQ(m.melanin.min, 0.001);
    EXPECT_DOUBLE_EQ(m.spectrum_step_nm, 2);
    EXPECT_FALSE(m.source_text.empty());
}

TEST(ModelConfig, UnknownKeyIsAnErrorWithPosition) {
    std::string t = replace(shipped_text(), "[geometry]\n", "[geometry]\nthicknes_um = 3\n");
    expect_error(t, {"variant.toml:", "unknown key 'geometry.thicknes_um'"});
    expect_error(shipped_text() + "\n[extra]\nx = 1\n", {"unknown key 'extra'"});
}

TEST(ModelConfig, MissingKeyIsAnError) {
    std::string t = replace(shipped_text(), "molar_mass = { value = 585.0, unit = \"g/mol\", source = \"Aliaga et al. 2023 (MODEL.md)\" }\n", "");
    expect_error(t, {"missing key 'bilirubin.molar_mass'"});
}

TEST(ModelConfig, OutOfRangeValueNamesKeyValueAndRange) {
    std::string t = replace(shipped_text(), "volume_fraction = { value = 0.7", "volume_fraction = { value = 1.7");
    expect_error(t, {"variant.toml:", "water.volume_fraction.value", "1.7", "[0, 1]"});
    t = replace(shipped_text(), "thickness_um = { min = 10.0", "thickness_um = { min = -10.0");
    expect_error(t, {"ranges.thickness_um.min", "-10", "valid range"});
    t = replace(shipped_text(), "thickness_um = { min = 10.0, max = 350.0", "thickness_um = { min = 350.0, max = 10.0");
    expect_error(t, {"ranges.thickness_um", "inverted"});
    t = replace(shipped_text(), "stop = { value = 1000.0", "stop = { value = 300.0");
    expect_error(t, {"spectrum.stop", "must exceed start"});
}

TEST(ModelConfig, WrongUnitIsAnError) {
    std::string t = replace(shipped_text(), "concentration = { value = 150.0, unit = \"g/L\"", "concentration = { value = 150.0, unit = \"mg/L\"");
    expect_error(t, {"hemoglobin.concentration.unit", "'mg/L'", "expected 'g/L'"});
}

TEST(ModelConfig, BadEnumAndSyntaxAndMissingTable) {
    expect_error(replace(shipped_text(), "exit = \"index_matched\"", "exit = \"mirror\""),
                 {"geometry.exit", "'mirror'", "index_matched, fresnel"});
    expect_error(replace(shipped_text(), "[geometry]", "[geometry"), {"variant.toml:", "syntax"});
    expect_error(replace(shipped_text(), "data/water_absorption.csv", "data/nope.csv"),
                 {"water.table", "does not exist"});
    EXPECT_THROW(load_model_config("/nonexistent/model.toml"), std::runtime_error);
}

TEST(ModelConfig, WaterAndExitAreSelectable) {
    std::string t = replace(shipped_text(), "enabled = true", "enabled = false");
    t = replace(t, "exit = \"index_matched\"", "exit = \"fresnel\"");
    ModelConfig m = parse_variant(t);
    EXPECT_FALSE(m.water_enabled);
    EXPECT_EQ(m.exit, ExitBoundary::Fresnel);
}

}  // namespace
}  // namespace skinspace
