#pragma once
// Layer names of a skinspace maps EXR (DESIGN.md "Conventions"), shared by invert,
// reconstruct, edit and demo. Parameters in natural units: fractions in (0, 1], thickness in
// micrometres; occlusion o in (0, 1] with albedo = o * albedo(params).
#include <array>

#include <stdexcept>
#include <string>

#include "image/exr_layers.h"
#include "physics/skin_params.h"
#include "table/grid.h"

namespace skinspace {

inline constexpr std::array<const char*, kParamCount> kParamLayers = {
    "params.melanin", "params.eumelanin_ratio", "params.blood", "params.oxygenation", "params.thickness_um"};
inline constexpr const char* kOcclusionLayer = "params.occlusion";
inline constexpr std::array<const char*, kParamCount + 1> kUncertaintyLayers = {
    "uncertainty.melanin", "uncertainty.eumelanin_ratio", "uncertainty.blood",
    "uncertainty.oxygenation", "uncertainty.thickness_um", "uncertainty.occlusion"};
inline constexpr const char* kResidualLayer = "fit.residual_de00";  // CIEDE2000 of the fit
inline constexpr const char* kInGamutLayer = "fit.in_gamut";        // 1 / 0
// 1 where the pixel was inverted, 0 where the mask excluded it (then params are 0 and
// reconstruct passes albedo.R/G/B through).
inline constexpr const char* kMaskLayer = "fit.mask";
// The input albedo in the working space (linear Rec.709 / sRGB primaries, D65).
inline constexpr std::array<const char*, 3> kAlbedoLayers = {"albedo.R", "albedo.G", "albedo.B"};
// The same albedo as the file's default layer (what OpenCV and viewers show).
inline constexpr std::array<const char*, 3> kDefaultRgbLayers = {"R", "G", "B"};

// Attribute names (EXR string attributes).
inline constexpr const char* kAttrSource = "skinspace:source";             // input image path
inline constexpr const char* kAttrSourceSpace = "skinspace:source_colorspace";
inline constexpr const char* kAttrTable = "skinspace:table";               // table path
inline constexpr const char* kAttrTableId = "skinspace:table_id";          // table_identity() hex
inline constexpr const char* kAttrMethod = "skinspace:method";
inline constexpr const char* kAttrVersion = "skinspace:version";
inline constexpr const char* kAttrCreated = "skinspace:created_utc";
inline constexpr const char* kAttrEdits = "skinspace:edits";               // edit history, one per line
inline constexpr const char* kAttrExposure = "skinspace:exposure";         // float: the gain applied (1 = none)

// Throws std::runtime_error naming the file when it lacks a params.* layer (not a maps file).
inline void require_maps_layers(const LayeredExrReader& in) {
    for (const char* name : kParamLayers)
        if (!in.has_channel(name))
            throw std::runtime_error("'" + in.path() + "' is not a skinspace maps file: it has no '" + name +
                                     "' layer (make one with `skinspace invert IMAGE -o maps.exr`)");
}

}  // namespace skinspace
