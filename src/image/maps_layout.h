#pragma once
// `--layout per-map`: a maps EXR split into one file per map, for tools that read one layer at
// a time (texture painters, game engines, compositors without layer support).
//
// Files written into `dir` (created if missing), each with its map as the single channel Y
// (colour as R, G, B), the source's data / display windows, colorSpace, chromaticities and
// skinspace:* attributes, and the source's HALF / FLOAT storage:
//   albedo.exr                 albedo.R/G/B (the default R, G, B layer is the same data)
//   melanin.exr, blood.exr, .. params.<map>
//   occlusion.exr              params.occlusion
//   residual_de00.exr, in_gamut.exr, mask.exr   fit.*
//   uncertainty_<map>.exr      uncertainty.<map>
// Any other layer.channel goes to <layer>_<channel>.exr. Each file is written atomically.
// Returns the paths written. Throws std::runtime_error naming the file on any I/O error.
// Thread-safety: one call per output directory.
#include <string>
#include <vector>

namespace skinspace {

std::vector<std::string> split_maps_per_layer(const std::string& maps_path, const std::string& dir,
                                              const std::string& compression = "piz");

}  // namespace skinspace
