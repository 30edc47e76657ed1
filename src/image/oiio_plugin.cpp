#include "image/oiio_plugin.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <vector>

namespace skinspace {

namespace {

namespace fs = std::filesystem;

constexpr const char* kPluginFile = "libskinspace_oiio.so";

fs::path this_module_dir() {
    Dl_info info{};
    std::error_code ec;
    if (dladdr(reinterpret_cast<void*>(&this_module_dir), &info) && info.dli_fname && *info.dli_fname) {
        fs::path p = fs::canonical(info.dli_fname, ec);
        if (!ec) return p.parent_path();
    }
    fs::path p = fs::canonical("/proc/self/exe", ec);
    return ec ? fs::path() : p.parent_path();
}

std::vector<std::string> candidates() {
    std::vector<std::string> c;
    if (const char* env = std::getenv("SKINSPACE_OIIO_PLUGIN"); env && *env) c.push_back(env);
    const fs::path dir = this_module_dir();
    if (!dir.empty()) {
        c.push_back((dir / kPluginFile).string());
        // An install prefix above: <prefix>/bin/skinspace, <prefix>/lib/python3/dist-packages/
        // skinspace/_skinspace.so, ... -> <prefix>/<libdir>/skinspace/.
        for (fs::path up = dir.parent_path(); !up.empty(); up = up.parent_path()) {
            c.push_back((up / SKINSPACE_INSTALL_LIBDIR / "skinspace" / kPluginFile).string());
            if (up == up.root_path()) break;
        }
    }
    c.push_back(SKINSPACE_OIIO_BUILD_PATH);
    c.push_back(SKINSPACE_OIIO_INSTALL_PATH);
    return c;
}

const OiioPlugin* load() {
    std::string tried;
    for (const std::string& path : candidates()) {
        std::error_code ec;
        if (!fs::exists(path, ec)) {
            tried += (tried.empty() ? "" : ", ") + path;
            continue;
        }
        // RTLD_LOCAL: OpenImageIO's libraries stay out of the global namespace.
        void* h = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!h) throw std::runtime_error(std::string("cannot load the image plugin '") + path + "': " + dlerror());
        using Entry = const OiioPlugin* (*)();
        auto entry = reinterpret_cast<Entry>(dlsym(h, "skinspace_oiio_plugin"));
        const OiioPlugin* p = entry ? entry() : nullptr;
        if (!p || p->abi != kOiioPluginAbi)
            throw std::runtime_error("the image plugin '" + path + "' is from another skinspace build (ABI " +
                                     std::to_string(p ? p->abi : -1) + ", this one needs " +
                                     std::to_string(kOiioPluginAbi) + "); reinstall skinspace");
        return p;
    }
    throw std::runtime_error("cannot read or write PNG / JPEG / TIFF: the image plugin " + std::string(kPluginFile) +
                             " is missing (tried " + tried +
                             "); reinstall skinspace, set $SKINSPACE_OIIO_PLUGIN to its path, or use EXR files");
}

}  // namespace

const OiioPlugin& oiio_plugin() {
    static std::once_flag once;
    static const OiioPlugin* plugin = nullptr;
    static std::string error;
    std::call_once(once, [] {
        try {
            plugin = load();
        } catch (const std::exception& e) {
            error = e.what();
        }
    });
    if (!plugin) throw std::runtime_error(error);
    return *plugin;
}

}  // namespace skinspace
