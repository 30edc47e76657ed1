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
// Deterministic in (width, height, seed). Thread-safety: pure function.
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

FaceMaps synthesize_face(int width, int height, uint32_t seed = 1);

}  // namespace skinspace
