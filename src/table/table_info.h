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
    SkinTable table;         // filled when intact (spectra kept; stderr decoded)
    double stderr_median = 0, stderr_max = 0;  // of R over all nodes and wavelengths
};

TableInfo inspect_table(const std::string& path);
std::string table_info_text(const TableInfo& info);
std::string table_info_json(const TableInfo& info);

}  // namespace skinspace
