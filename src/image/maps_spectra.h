#pragma once
// The spectra of a maps EXR as a spectral set (the layout of color/spectra_csv.h), so that the
// reports (`skinspace report ... --maps face_maps.exr`) can place a face beside measured skin.
// Pixels: those the inversion explained (fit.in_gamut 1, or every inverted pixel when the file
// has no fit layers), taken on a regular grid of at most max_samples; each spectrum is
// o * R(params) on the table's wavelengths from the forward map (the albedo the maps stand
// for, occlusion included). Names "x<col>_y<row>". Throws naming the file when it is not a
// maps file or no pixel is usable.
#include <string>

#include "color/spectra_csv.h"
#include "forward/forward_map.h"

namespace skinspace {

MeasuredSpectra spectra_from_maps(const ForwardMap& forward, const std::string& maps_path, size_t max_samples = 2000);

}  // namespace skinspace
