#pragma once
// Summary of a table file for `skinspace info`: grid, ranges, wavelengths, walks, provenance,
// size and the checksum status. Never throws for a damaged file: `intact` is false and
// `problem` says which dataset (or the attributes) failed.
#include <string>

#include "table/skin_table.h"

namespace skinspace {

struct TableInfo {
    std::string path;
    bool intact = false;
    std::string problem;     // empty when intact
    uint64_t file_bytes = 0;
    SkinTable table;         // filled when intact (spectra kept; stderr summarised below, not kept)
    double stderr_median = 0, stderr_max = 0;  // of R over all nodes and wavelengths
};

// Which model constants a table was baked from, named by comparing the model TOML text stored
// in the table (provenance.model_toml, byte for byte) with the shipped configs under
// config_dir(): "paper" (config/model.toml, Aliaga et al. 2023), "calibrated"
// (config/model_calibrated.toml) or "custom". The digest is FNV-1a 64 of the stored text, so
// two tables of the same custom model show the same digest.
struct ModelIdentity {
    std::string name;         // paper | calibrated | custom
    std::string description;  // one line for `info`
    std::string digest_hex;
};
ModelIdentity identify_model(const std::string& model_toml);

TableInfo inspect_table(const std::string& path);
std::string table_info_text(const TableInfo& info);
std::string table_info_json(const TableInfo& info);

}  // namespace skinspace
