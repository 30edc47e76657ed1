// libFuzzer target: the TOML config parser (config/toml_reader.h) through both of its users,
// the model config (config/model_config.h) and the bake config (table/bake_config.h). Each
// input is parsed as both. Relative paths in the input (model = "model.toml", table files)
// resolve against the shipped config/ folder, so a seed can reach the full validation.
// A std::exception is the expected refusal; anything else is a bug.
#include <cstdint>
#include <exception>
#include <string>

#include "config/model_config.h"
#include "bake/bake_config.h"

namespace {
const std::string kConfigDir = std::string(SKINSPACE_ROOT_DIR) + "/config";
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size);
    try {
        skinspace::parse_model_config(text, kConfigDir + "/fuzz_model.toml", kConfigDir);
    } catch (const std::exception&) {
    }
    try {
        skinspace::BakeConfig c = skinspace::parse_bake_config(text, kConfigDir + "/fuzz_bake.toml", kConfigDir);
        (void)c.identity_hash();
    } catch (const std::exception&) {
    }
    return 0;
}
