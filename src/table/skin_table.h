#pragma once
// A baked skin table in memory: the grid, the wavelengths and per node the spectrum (stored
// as a PCA of ln R or in full), its Monte Carlo standard error, and the node colours (XYZ,
// linear sRGB, CIELAB under D65 / CIE 1931 2-degree, computed from the uncompressed spectra).
// See lut/README.md for the file layout. A plain value; read-only sharing is thread-safe.
//
// A table read without its spectra (TableReadOptions::load_spectra = false: what the inverse
// and the colours need, a third of the memory and time of a full read) has spectra_loaded false
// and empty spectrum arrays; spectrum() and every spectrum path built on it (ForwardMap) throw
// std::logic_error instead of reading them.
#include <cstdint>
#include <string>
#include <vector>

#include "table/grid.h"

namespace skinspace {

struct TableProvenance {
    std::string model_toml;     // full resolved model config text
    std::string bake_toml;      // the bake config text
    uint64_t seed = 0;
    uint64_t walks_per_wavelength = 0;
    std::string code_version;
    std::string created_utc;    // ISO 8601
    double wall_time_s = 0;     // of the Monte Carlo + reweighting (summed over shards)
    std::string boundary;       // index_matched | fresnel
    std::string bias_bound;     // statement of the cut-off bias
    uint64_t walks_capped = 0;  // walks cut by the safety cap, all wavelengths
    double pca_rms_error = 0;      // RMS over nodes and wavelengths of R(PCA) - R, reflectance
    double pca_max_abs_error = 0;  // largest |R(PCA) - R|
};

struct SkinTable {
    Grid grid;
    std::vector<double> wavelengths_nm;  // W
    // Spectra: when pca_components > 0, ln R(node) = mean_ln_r + coefficients(node) . basis;
    // otherwise `full_spectra` holds R (node-major, W per node).
    int pca_components = 0;
    std::vector<float> mean_ln_r;     // W
    std::vector<float> basis;         // C x W
    std::vector<float> coefficients;  // N x C
    std::vector<float> full_spectra;  // N x W (pca_components == 0)
    // False when the file was read without the spectra above (they are then empty, while
    // pca_components still says how they are stored in the file).
    bool spectra_loaded = true;
    // Standard error of R, stored with 8 bits per value as a log code (see table_io.h).
    std::vector<float> spectra_stderr;  // N x W, decoded on load (may be empty when skipped)
    std::vector<float> xyz, rgb_linear, lab;  // N x 3 each
    TableProvenance provenance;

    size_t nodes() const { return grid.node_count(); }
    size_t wavelengths() const { return wavelengths_nm.size(); }
    // Reconstructed reflectance of one node on all wavelengths (writes W values). Throws
    // std::logic_error when the spectra were not loaded (require_spectra).
    void spectrum(size_t node, float* out) const;
    // Throws std::logic_error naming `what` (the caller that needs the spectra) and what to do
    // when spectra_loaded is false; does nothing otherwise.
    void require_spectra(const char* what) const;
};

}  // namespace skinspace
