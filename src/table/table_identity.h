#pragma once
// The identity of a baked table: what the derived files (RGB cache, MLP weights, maps EXRs)
// record so that one made from another table is refused, not silently reused.
// Pure function; thread-safe.
#include <cstdint>

#include "table/skin_table.h"

namespace skinspace {

// FNV-1a 64 over a table's grid description, wavelengths and node XYZ (what the forward map's
// colours, hence the inverse, depend on), seeded with its provenance seed and created_utc.
uint64_t table_identity(const SkinTable& table);

}  // namespace skinspace
