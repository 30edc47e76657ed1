#pragma once
// Where the RGB cache of a table comes from: the file beside the table when it is usable for
// the inverse at hand, else a fresh build (saved for the default inverse options). One policy
// for every caller of method cache (CSV colours, images, the Python module).
// Thread-safety: call from one thread (the build runs OpenMP).
#include <optional>
#include <string>

#include "inverse/rgb_cache.h"

namespace skinspace {

// The cache at `path` when it exists and is usable for `inverse` (built from its table, solved
// by an inverse of the same identity); otherwise nullopt, with the reason in `why`.
std::optional<RgbCache> load_usable_cache(const InverseMap& inverse, const std::string& path, std::string& why);

// The CSV colours' policy (no build: a few colours never pay for a 64^3 solve): the usable
// cache at <table>.cache, else nullopt so that the caller takes flann. When a file is there
// but cannot be used (damaged, another table, another inverse), one note on stderr says why,
// so that a silently slower method is never a surprise.
std::optional<RgbCache> load_cache_if_usable(const InverseMap& inverse, const std::string& table_path);

// Loads <table>.cache (cache_path_for; table_path "" = the default table) when
// load_usable_cache takes it; otherwise builds the full default cache (64^3, ~2.4 min on 2
// cores for lut/default.h5: every lattice point is solved, off-gamut ones by projection) and,
// for the default inverse options only, saves it there atomically when the directory is
// writable (a note on stderr says which). A cache solved under other options is kept in
// memory, so that it never replaces the shared one.
RgbCache load_or_build_full_cache(const InverseMap& inverse, const std::string& table_path, bool progress);

}  // namespace skinspace
