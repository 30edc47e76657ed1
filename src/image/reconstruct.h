#pragma once
// reconstruct_albedo: a maps EXR (map_layers.h) -> an albedo EXR through the forward map:
// what `skinspace reconstruct` runs, and how edits become images.
//
// Output layers (floats):
//   R, G, B                 the albedo o * albedo(params) (occlusion keep, the default, so that
//                           inverting and reconstructing gives the input back) or albedo(params)
//                           (occlusion remove: de-lit), in `color_space` (OCIO; default the
//                           working linear Rec.709);
//   band_<nm>nm.Y           reflectance at each requested wavelength (linear interpolation of
//                           the table spectrum; o applied as for RGB), e.g. band_850nm.Y;
//   render_<illuminant>.R/G/B  the same albedo lit by another CIE illuminant (XYZ under it, white
//                           Y = 1, then the working-space matrix without chromatic adaptation:
//                           the light's colour shows), converted like R, G, B.
// Pixels the inversion excluded (fit.mask 0) keep their albedo.R/G/B, converted; their bands
// and illuminant renders are 0. Layer names have two parts (layer.channel), so channel-grouping
// readers (Nuke, OIIO) see one layer per band and render, none clashing with A (alpha).
//   fit.invalid             1 where the pixel's params or occlusion are non-finite or outside
//                           the table's ranges (image/maps_check.h): rendered 0 everywhere,
//                           never as a colour; counted in the returned MapsValidity.
// Streams in strips like invert_texture; output atomic. Throws naming the file or the bad
// option (band outside the table's wavelengths, unknown illuminant listing the valid names).
#include <string>
#include <vector>

#include "forward/forward_map.h"
#include "image/exr_layers.h"
#include "image/maps_check.h"

namespace skinspace {

struct ReconstructOptions {
    std::string color_space;  // output space; "" = working linear Rec.709
    std::string ocio_config;  // "" = $OCIO if set, else the shipped config
    std::vector<double> bands_nm;
    std::vector<std::string> illuminants;
    bool keep_occlusion = true;
    int strip_rows = 64;
    bool progress = true;
    ExrWriteOptions exr;
};

MapsValidity reconstruct_albedo(const ForwardMap& forward, const std::string& maps_path, const std::string& output,
                        const ReconstructOptions& options);

// "850,940" or "700:1000:50" (start:stop:step, inclusive) -> wavelengths in nm.
std::vector<double> parse_band_list(const std::string& text);

}  // namespace skinspace
