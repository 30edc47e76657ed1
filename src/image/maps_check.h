#pragma once
// What reconstruct and edit check in a maps EXR before trusting it:
//  - its table: skinspace:table_id (written by invert) against the table in use; maps made with
//    another table would be rendered with the wrong spectra, silently;
//  - each pixel: the five params finite and inside the table's ranges, occlusion finite and in
//    [0, 1] (a maps file may have been edited, forged or damaged).
// Thread-safety: MapPixelCheck is immutable after construction (valid() is const).
#include <cstdint>
#include <string>

#include "image/exr_layers.h"
#include "physics/skin_params.h"
#include "table/skin_table.h"

namespace skinspace {

// Compares the maps' skinspace:table_id with table_identity(table). A different id throws
// std::runtime_error naming both ids, the table the maps name (skinspace:table) and what to do
// (--table that table, or --force-table), unless `force`. Returns a warning ("" when none) for
// a missing or empty id, or a mismatch accepted by `force`.
std::string check_maps_table(const LayeredExrReader& maps, const SkinTable& table, const std::string& table_path,
                             bool force);

// Per-pixel validity. Ranges: each axis's [min, max] widened by 1e-3 of its span (half floats
// store params with a relative step of 4.9e-4, so an exact range end may read back just past
// it); occlusion [0, 1.001].
class MapPixelCheck {
public:
    explicit MapPixelCheck(const SkinTable& table);
    bool params_valid(const float p[kParamCount]) const;
    static bool occlusion_valid(float o) { return o >= 0.0f && o <= 1.001f; }  // false for NaN

private:
    float m_lo[kParamCount], m_hi[kParamCount];
};

// Counts of invalid pixels found by a run (masked-out pixels are not counted).
struct MapsValidity {
    uint64_t pixels = 0, bad_params = 0, bad_occlusion = 0;
    // "N of M pixels of 'path' have non-finite or out-of-range params (P) or occlusion (O): <what
    // was done>", or "" when all are valid.
    std::string warning(const std::string& path, const std::string& what_was_done) const;
};

}  // namespace skinspace
