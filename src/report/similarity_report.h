#pragma once
// Spectral-similarity report: how close the table's spectra come to each measured spectrum.
//
// For every measured spectrum m two model spectra are compared with it (metrics of
// spectral_metrics.h, on m's own grid, model spectra linearly interpolated from the table grid,
// only the bands m actually measured - filled bands never count):
//   * closest: the table node whose spectrum has the least RMS to m over the measured bands
//     inside the table range (380-1000 nm) - the best the table can do spectrally;
//   * recovered: o * R(p) from m's RGB through the inverse (report_inputs.h) - what a texture
//     gets;
//   * baseline: the "mean measured spectrum" scaled to m's D65 Y (measured_baseline.h) - the
//     trivial answer the model has to beat. Fitted on the other sets of the report (all of them
//     pooled); with a single set, on the set's other spectra (leave-one-out). "fit_on" says which.
// NIR band ratios (model / measured, median over measured bands, measured_baseline.h) in
// 850-950 nm and 750-850 nm, for all three (in "full"; NaN for a set not measured there).
// Ranges: "vis" = measured bands in 380-780 nm; "full" = measured bands in the table range,
// 380-1000 nm (for a set measured only to 700 nm the two coincide). RMS, GFC and spectral angle
// are given for both.
// Worst cases: the worst_cases spectra of largest recovered full-range RMS, with the measured,
// recovered and closest spectra for the overlay figure.
//
// JSON: "kind": "similarity", "table" {path, nodes, wavelength_nm}, "ranges_nm" {vis, full},
// "sets" [{label, path, count, names, measured_range_nm, closest {node, params, vis {rms, gfc,
// angle_deg}, full {rms, gfc, angle_deg, nir_850_950, nir_750_850}}, recovered {params, occlusion,
// residual_de00, in_gamut, vis, full}, baseline {fit_on, vis, full},
// summary {closest|recovered|baseline: {vis|full: {rms|gfc|angle_deg[|nir_850_950|nir_750_850]:
// {median, p95, max, min, ...}}}},
// worst [{index, name, wavelength_nm, measured, measured_mask, recovered, closest}]}].
// params are [melanin, eumelanin_ratio, blood, oxygenation, thickness_um].
//
// Cost: the closest search is two float matrix products per block of nodes (masked squared
// distances), ~N x bands x spectra multiply-adds. Float cancellation there is ~1e-7 of the
// squared norm, more than the gap between near-identical nodes, so it only shortlists the 16
// nearest per spectrum; those are re-ranked exactly in double (ties: the lower node index).
// Thread-safety: free function (OpenMP / Eigen inside). Throws what the inputs throw.
#include <vector>

#include <nlohmann/json.hpp>

#include "report/report_inputs.h"

namespace skinspace {

struct SimilarityOptions {
    size_t worst_cases = 4;
    size_t block_nodes = 8192;  // nodes reconstructed per step of the closest search
};

nlohmann::json similarity_report(const ReportTable& table, const InverseMap& inverse,
                                 const std::vector<MeasuredSet>& sets, const SimilarityOptions& options = {});

// Index of the closest table node (least RMS over use[s] bands) for every spectrum of `m`.
// use: one mask per spectrum over m.wavelength_nm; masked-out bands and bands outside the table
// range are ignored. A spectrum with no usable band gets node 0.
std::vector<size_t> closest_nodes(const SkinTable& table, const MeasuredSpectra& m,
                                  const std::vector<std::vector<bool>>& use, size_t block_nodes = 8192);

// Parameter values of a table node (grid order, natural units).
SkinParams node_params(const Grid& grid, size_t node);

}  // namespace skinspace
