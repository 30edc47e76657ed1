#pragma once
// What every report reads: the measured sets (user CSVs), the table with its maps, and the
// "recovered" spectra of measured colours (what a texture gets).
//
// Measured sets: the layout of color/spectra_csv.h (its filling rule and its
// "FILE:LINE:COLUMN: ..." errors). load_measured_set() adds one check of its own before the
// per-spectrum ones: a file whose wavelength rows with any measured value all lie outside
// 380-780 nm throws std::runtime_error "FILE: measured set covers A-B nm, entirely outside
// 380-780 nm ...", because no colour (and no report) can be computed from it. Bands beyond the
// table's 380-1000 nm are kept in the set but ignored by the spectral comparisons.
//
// Recovered spectrum of a measured spectrum m (RecoveredSet): XYZ of m under D65 / CIE 1931
// 2-degree (ColorMatcher on m's grid, filled values) -> linear sRGB (srgb.h) -> InverseMap
// (parameters p and occlusion o with rgb = o * albedo(p)) -> o * R(p) from the ForwardMap on the
// table grid. The factor o keeps the recovered spectrum's D65 colour equal to the fitted colour
// (its dE00 to m under D65 is the inverse's residual), so what remains under other illuminants
// is metamerism, not brightness.
//
// Thread-safety: free functions; the batch parts run OpenMP loops internally.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "color/spectra_csv.h"
#include "forward/forward_map.h"
#include "inverse/inverse_map.h"

namespace skinspace {

struct MeasuredSet {
    MeasuredSpectra spectra;       // filled values, measured mask, notes
    std::string label;             // file name without directory and extension
    double measured_min_nm = 0;    // first / last wavelength with any measured value
    double measured_max_nm = 0;
};

MeasuredSet load_measured_set(const std::string& path);

struct ReportTable {
    std::string path;
    std::shared_ptr<const SkinTable> table;
    std::shared_ptr<const ForwardMap> forward;
};

// Empty path = the shipped lut/default.h5 (load_map_table: missing file -> how to bake one).
ReportTable load_report_table(const std::string& path);
// The same from a table already in memory (tests); `path` only labels it.
ReportTable make_report_table(std::shared_ptr<const SkinTable> table, const std::string& path);

// Calls fn(first_node, count, spectra) for consecutive blocks of table nodes, spectra being
// count x W floats (row-major, table grid) reconstructed by SkinTable::spectrum (OpenMP inside
// a block). fn runs on the calling thread, blocks in node order.
void for_each_node_block(const SkinTable& table, size_t block_nodes,
                         const std::function<void(size_t, size_t, const float*)>& fn);

class RgbCache;  // inverse/rgb_cache.h

struct RecoveredSet {
    Eigen::MatrixX3d xyz_d65;                  // measured colour, n x 3
    std::vector<InverseResult> inverse;        // parameters, occlusion, residual per spectrum
    Eigen::MatrixXd spectra;                   // n x W (table grid): o * R(p)
};

// RGB (D65 XYZ of each spectrum -> linear sRGB) -> inverse -> o * R(p). With `cache`, the
// inverse is the RGB cache's path with its default refinement (cache_batch.h invert_with_cache,
// untrusted: what `invert --method cache` and a texture get), else `inverse` itself (the fit).
RecoveredSet recover_spectra(const InverseMap& inverse, const MeasuredSpectra& measured,
                             const RgbCache* cache = nullptr);

// Summary of a distribution for the JSON (and the box plots, which draw these numbers rather
// than computing their own): {min, p5, q25, median, q75, p95, max, n} by quantile()
// (spectral_metrics.h); NaNs are skipped and not counted.
nlohmann::json distribution_summary(const std::vector<double>& values);

// The bands of `measured` spectrum s that were measured (not filled) and lie in [lo_nm, hi_nm].
std::vector<bool> measured_bands(const MeasuredSpectra& measured, size_t s, double lo_nm, double hi_nm);

}  // namespace skinspace
