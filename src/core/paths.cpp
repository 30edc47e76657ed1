#include "core/paths.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace skinspace {

namespace {

namespace fs = std::filesystem;

// The file holding this function's code: the executable or the shared object it is linked into.
fs::path this_module() {
    Dl_info info{};
    std::error_code ec;
    if (dladdr(reinterpret_cast<void*>(&this_module), &info) && info.dli_fname && *info.dli_fname) {
        fs::path p = fs::canonical(info.dli_fname, ec);
        if (!ec) return p;
    }
    fs::path p = fs::canonical("/proc/self/exe", ec);
    return ec ? fs::path() : p;
}

std::string find_root() {
    std::error_code ec;
    const fs::path module = this_module();
    for (fs::path dir = module.parent_path(); !dir.empty(); dir = dir.parent_path()) {
        const fs::path data = dir / "share" / "skinspace";
        if (fs::exists(data / "config" / "model.toml", ec)) return data.string();
        if (dir == dir.root_path()) break;
    }
    return SKINSPACE_INSTALL_DATADIR;
}

}  // namespace

std::string root_dir() {
    // $SKINSPACE_ROOT is read at every call (tests set it); the search runs once.
    const char* env = std::getenv("SKINSPACE_ROOT");
    if (env && *env) return env;
    static const std::string found = find_root();
    return found;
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
