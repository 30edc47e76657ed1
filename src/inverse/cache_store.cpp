#include "inverse/cache_store.h"

#include <cstdio>
#include <filesystem>

#include "core/paths.h"

namespace skinspace {

std::optional<RgbCache> load_usable_cache(const InverseMap& inverse, const std::string& path, std::string& why) {
    std::error_code ec;  // (a link loop or a dangling link is something: loading it says why it fails)
    if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) {
        why = "there is none";
        return std::nullopt;
    }
    try {
        return RgbCache::load(path, inverse.forward().table(), &inverse);
    } catch (const std::exception& e) {
        why = std::string("it cannot be used (") + e.what() + ")";
        return std::nullopt;
    }
}

std::optional<RgbCache> load_cache_if_usable(const InverseMap& inverse, const std::string& table_path) {
    const std::string p = cache_path_for(table_path.empty() ? default_table_path() : table_path);
    std::string why;
    auto c = load_usable_cache(inverse, p, why);
    std::error_code ec;
    if (!c && std::filesystem::exists(std::filesystem::symlink_status(p, ec)))
        std::fprintf(stderr, "skinspace: note: RGB cache '%s': %s; using --method flann (rebuild it with build-cache)\n",
                     p.c_str(), why.c_str());
    return c;
}

RgbCache load_or_build_full_cache(const InverseMap& inverse, const std::string& table_path, bool progress) {
    const std::string p = cache_path_for(table_path.empty() ? default_table_path() : table_path);
    // A cache is saved only for the default inverse: one solved under other options (e.g.
    // another --unoccluded-prior) is built for this run and kept in memory, so that it does not
    // replace the shared one.
    // (The defaults with the table's prior resolved, as InverseMap resolves them.)
    const bool shared = inverse.identity() == inverse_identity(resolve_prior(inverse.forward().table(), InverseOptions{}));
    std::string why = "the inverse options differ from the defaults";
    if (shared)
        if (auto c = load_usable_cache(inverse, p, why)) return std::move(*c);
    std::fprintf(stderr, "skinspace: note: RGB cache '%s': %s; building it (64^3, about 2-3 min on 2 cores)\n", p.c_str(),
                 why.c_str());
    RgbCacheOptions o;
    o.progress = progress;
    RgbCache cache = RgbCache::build(inverse, o);
    if (!shared) return cache;
    try {
        cache.save(p);
        std::fprintf(stderr, "skinspace: note: saved the RGB cache to '%s'\n", p.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "skinspace: note: could not save the RGB cache (%s); it is used from memory\n", e.what());
    }
    return cache;
}

}  // namespace skinspace
