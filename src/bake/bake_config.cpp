#include "bake/bake_config.h"
#include "core/input_limits.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "config/toml_reader.h"
#include "core/checksum.h"
#include "core/wavelength_grid.h"

namespace skinspace {
namespace {

std::string slurp(const std::string& path, const std::string& what) {
    (void)what;
    return read_input_text(path, InputKind::toml);  // bounded (core/input_limits.h)
}

}  // namespace

BakeConfig parse_bake_config(const std::string& text, const std::string& name,
                             const std::string& base_dir) {
    TomlReader r = TomlReader::from_string(text, name);
    BakeConfig c;
    std::filesystem::path model_path(r.string("bake.model"));
    if (model_path.is_relative()) model_path = std::filesystem::path(base_dir) / model_path;
    std::error_code ec;
    if (!std::filesystem::exists(std::filesystem::symlink_status(model_path, ec)))
        r.fail("bake.model", "model config '" + model_path.string() + "' does not exist");
    c.model = load_model_config(model_path.string());
    c.seed = (unsigned long long)r.integer("bake.seed", 0, (1ll << 62));
    // Below 1000 walks the standard error is too large for any table use; 1e9 walks per
    // wavelength would take days on one machine.
    c.walks_per_wavelength = (unsigned long long)r.integer("bake.walks", 1000, 1000000000);
    c.pca_components = int(r.integer("bake.pca_components", 0, 200));

    const ParameterRange* ranges[kParamCount] = {&c.model.melanin, &c.model.eumelanin_ratio,
                                                 &c.model.blood, &c.model.oxygenation,
                                                 &c.model.thickness_um};
    for (int a = 0; a < kParamCount; ++a) {
        std::string key = std::string("grid.") + kParamNames[size_t(a)];
        Axis& ax = c.grid.axes[size_t(a)];
        ax.name = kParamNames[size_t(a)];
        ax.nodes = int(r.integer(key + ".nodes", 2, 512));
        try {
            ax.warp = parse_warp(r.string(key + ".warp"));
        } catch (const std::invalid_argument& e) {
            r.fail(key + ".warp", e.what());
        }
        ax.min = ranges[a]->min;
        ax.max = ranges[a]->max;
    }
    if (r.has("bake.wavelengths")) {
        try {
            c.wavelengths_nm = parse_wavelengths_nm(r.string("bake.wavelengths"));
        } catch (const std::invalid_argument& e) {
            r.fail("bake.wavelengths", e.what());
        }
    } else {
        c.wavelengths_nm = uniform_grid_nm(c.model.spectrum_start_nm, c.model.spectrum_stop_nm,
                                           c.model.spectrum_step_nm);
    }
    if (c.pca_components > 0 && size_t(c.pca_components) > c.wavelengths_nm.size())
        r.fail("bake.pca_components", "value " + std::to_string(c.pca_components) +
                                          " exceeds the number of wavelengths (" +
                                          std::to_string(c.wavelengths_nm.size()) + ")");
    r.finish();
    c.source_path = name;
    c.source_text = text;
    return c;
}

BakeConfig load_bake_config(const std::string& path) {
    auto dir = std::filesystem::path(path).parent_path();
    return parse_bake_config(slurp(path, "bake config"), path, dir.empty() ? "." : dir.string());
}

unsigned long long BakeConfig::identity_hash() const {
    uint64_t h = fnv1a64(model.source_text);
    h = fnv1a64(source_text, h);
    h = fnv1a64(&seed, sizeof seed, h);
    return h;
}

}  // namespace skinspace
