#include "core/paths.h"

#include <cstdlib>
#include <string>

namespace skinspace {

std::string root_dir() {
    const char* env = std::getenv("SKINSPACE_ROOT");
    if (env && *env) return env;
    return SKINSPACE_ROOT_DIR;
}
std::string config_dir() { return root_dir() + "/config"; }
std::string default_model_config() { return config_dir() + "/model.toml"; }
std::string default_table_path() { return root_dir() + "/lut/default.h5"; }
const char* git_version();  // generated at build time (tools/cmake/write_version.cmake)

const char* version_string() {
    static const std::string v = std::string(SKINSPACE_VERSION) + "+" + git_version();
    return v.c_str();
}

}  // namespace skinspace
