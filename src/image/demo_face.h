#pragma once
// A synthetic face-like close-up with known maps, for `skinspace demo` and the tests: the
// truth against which inversion is measured.
//
// The frame is all skin (like a UV-unwrapped albedo), at (width x height) pixels, built from
// smooth value noise (own hash lattice, seeded) plus features placed in normalised
// coordinates (x, y in [0, 1], y down):
//   base      melanin 0.04-0.09, eumelanin ratio 0.72-0.76, blood 0.015-0.03, oxygenation
//             0.70-0.80, thickness 90-160 um, all slowly varying;
//   blush     two cheek blobs, blood up to +0.035;
//   freckles  ~180 small spots over nose and cheeks, melanin up to +0.08;
//   mole      one spot, melanin 0.32;
//   lips      an ellipse, blood 0.07, oxygenation 0.82, thickness 60 um, melanin lower;
//   stubble   tiny dark dots over the jaw: melanin 0.2, occlusion 0.8;
//   creases   nasolabial folds and under-eye creases carrying occlusion down to 0.55.
// All values lie inside the typical-skin ranges of MODEL.md (so inside every table's axes).
// With a FaceSkin from another prior's box (face_skin_for_box: a table's skin prior, where
// measured skin lies in its model) the base eumelanin ratio, oxygenation and thickness vary
// over the same shares of that box instead, and occlusion starts at the prior's centre (the
// creases and stubble then darken from there): a face as that prior says skin is.
// Deterministic in (width, height, seed, skin). Thread-safety: pure function.
#include <array>
#include <cstdint>
#include <vector>

#include "table/grid.h"

namespace skinspace {

struct FaceMaps {
    int width = 0, height = 0;
    std::array<std::vector<float>, kParamCount> params;  // natural units, axis order of grid.h
    std::vector<float> occlusion;                        // (0, 1]
};

// The slowly varying base of the face: value = base + spread * noise (noise in [0, 1]),
// clamped to [lo, hi]; occlusion starts at occlusion_base.
struct FaceSkin {
    float eumelanin_base = 0.72f, eumelanin_spread = 0.04f, eumelanin_lo = 0.70f, eumelanin_hi = 0.78f;
    float oxygenation_base = 0.70f, oxygenation_spread = 0.10f, oxygenation_lo = 0.6f, oxygenation_hi = 0.9f;
    float thickness_base_um = 90.0f, thickness_spread_um = 70.0f, thickness_lo_um = 50.0f, thickness_hi_um = 250.0f;
    float occlusion_base = 1.0f;
};

// The FaceSkin of a prior box (natural units, axis order of grid.h): eumelanin ratio from 1/4
// of the box over half its width, oxygenation from 1/3 over a third, thickness from 1/5 over
// 0.35 of it (MODEL.md's typical box gives the defaults above exactly), occlusion_base as given.
FaceSkin face_skin_for_box(const std::array<double, kParamCount>& box_min, const std::array<double, kParamCount>& box_max,
                           double occlusion_base);

FaceMaps synthesize_face(int width, int height, uint32_t seed = 1, const FaceSkin& skin = {});

}  // namespace skinspace
