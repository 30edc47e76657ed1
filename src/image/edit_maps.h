#pragma once
// edit_maps: parameter edits on a maps EXR -> a new maps EXR (`skinspace edit`); reconstruct
// renders the result.
//
// An edit is `<op><value>` on one map: "x1.3" (or "*1.3") multiplies, "+0.02" / "-0.02" adds,
// "=0.6" sets. Maps: the five parameters and occlusion. The result is clamped to the table's
// axis range (occlusion to [1e-3, 1]) so an edit never leaves the model.
// Presets (applied before explicit edits; values are what they change, chosen to stay in the
// typical-skin ranges of MODEL.md):
//   tan        melanin x1.8, eumelanin_ratio +0.02 (more, darker eumelanin after UV)
//   blush      blood x1.7, oxygenation +0.05 (dilated, arterial dermal vessels)
//   pallor     blood x0.5, oxygenation -0.05 (less, darker blood)
//   deocclude  occlusion =1 (removes baked shading from the albedo)
// Mask: a weight image of the same size (0..1); --feather PX softens its edges (Gaussian-like,
// sigma ~ PX / 2 by three box passes). The edited value is old + w (new - old), so w = 0
// leaves a pixel bit-identical and w = 1 gives the full edit. Pixels excluded by the
// inversion's mask (fit.mask 0) are never edited.
// Every channel not edited is copied exactly, with its storage type (HALF stays HALF); an
// identity edit (x1, +0) gives bit-identical maps. The edit history is appended to the
// "skinspace:edits" attribute. Output atomic; streams in strips (the mask is held whole).
#include <string>
#include <vector>

#include "forward/forward_map.h"
#include "image/exr_layers.h"
#include "image/maps_check.h"

namespace skinspace {

struct ParamEdit {
    int map = 0;   // 0..4 = parameter (grid.h order), 5 = occlusion
    char op = 'x'; // 'x' multiply, '+' add, '=' set
    double value = 1;
};

// `map_name` is "melanin", ..., "thickness_um" or "occlusion"; `text` as above. Throws naming
// the text and the accepted forms.
ParamEdit parse_param_edit(const std::string& map_name, const std::string& text);
// The edits of a preset name; throws listing the presets.
std::vector<ParamEdit> preset_edits(const std::string& preset);
std::vector<std::string> preset_names();

struct EditOptions {
    std::vector<ParamEdit> edits;
    std::string mask_path;
    double feather_px = 0;
    int strip_rows = 64;
    ExrWriteOptions exr;  // compression
    std::string description;  // appended to skinspace:edits (the command line, say)
};

// Pixels whose params or occlusion are invalid (image/maps_check.h) are not edited (copied as
// they are, so reconstruct still flags them) and are counted in the returned MapsValidity.
MapsValidity edit_maps(const ForwardMap& forward, const std::string& maps_path, const std::string& output,
               const EditOptions& options);

// In place: three box-blur passes of `radius`-derived width over a width x height weight map.
void feather_mask(std::vector<float>& mask, int width, int height, double feather_px);

}  // namespace skinspace
