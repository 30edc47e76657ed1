#pragma once
// What a bake makes: the grid, the Monte Carlo budget and the storage, read from a bake TOML
// (config/default.toml documents every key). The model constants come from the model TOML
// that it names. Throws std::runtime_error naming file:line:col, key, value and valid range.
#include <string>
#include <vector>

#include "config/model_config.h"
#include "table/grid.h"

namespace skinspace {

struct BakeConfig {
    ModelConfig model;
    Grid grid;
    std::vector<double> wavelengths_nm;  // bake.wavelengths if given, else the model's [spectrum]
    unsigned long long seed = 1;
    unsigned long long walks_per_wavelength = 250000;
    int pca_components = 20;  // spectra stored as a PCA of ln R; 0 = full spectra (float32)
    std::string source_path, source_text;
    // A hash of everything that changes the numbers (model text, bake text, seed): a
    // checkpoint made under another hash is never reused.
    unsigned long long identity_hash() const;
};

BakeConfig load_bake_config(const std::string& path);
BakeConfig parse_bake_config(const std::string& text, const std::string& name,
                             const std::string& base_dir);

}  // namespace skinspace
