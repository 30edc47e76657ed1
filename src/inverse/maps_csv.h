#pragma once
// The CSV tables of `skinspace forward` and `skinspace invert`: reading the inputs, running the
// maps and formatting the outputs (numbers with %.9g). Kept out of the CLI so tests reach it.
//
// Input files are read with read_csv_table (header required, '#' comment lines allowed, rows in
// any order, no empty cells). Columns are found by name, in any order; a missing column throws
// naming the file and the columns it has. A cell that is not a finite number throws
// "FILE:LINE:COL: ..." (read_csv_table), so "nan" text is a file error; negative or zero numbers
// are valid rows (the maps clamp / flag them, see below).
//
// Forward table: the input's columns (as read; one named like an output column, e.g. the b of
// invert's r,g,b, is echoed as input_<name>) + X,Y,Z,L,a,b,r_lin,g_lin,b_lin,clamped and,
// with spectra, R_<nm> per table wavelength. With an `occlusion` column o, colour and spectrum
// are o times the albedo's (rgb = o * albedo(p), XYZ likewise, L*a*b* of that XYZ); o must be in
// [0, 1], else "FILE:LINE:COL: occlusion = v is outside [0, 1]". Parameters outside the table's
// ranges are clamped to them and the row gets clamped = 1 (ForwardMap).
//
// Inverse table: r,g,b (as read, in the input's colour space) + melanin, eumelanin_ratio, blood,
// oxygenation, thickness_um, occlusion, residual_de00, in_gamut (0/1) and
// uncertainty_<parameter> for the five parameters and occlusion (InverseResult). Colours that
// the map cannot explain (negative, zero, far outside the skin gamut) come out with in_gamut 0;
// nothing about a colour throws.
//
// Thread-safety: free functions without shared state; the maps' batch calls run OpenMP.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "color/srgb.h"  // kWorkingColorSpace
#include "core/csv_table.h"
#include "inverse/inverter.h"

namespace skinspace {


// Values of a named column, including the first (abscissa) column of the CsvTable; throws
// std::runtime_error "PATH: no column named 'name' (columns: ...)" when absent.
const std::vector<double>& csv_column(const CsvTable& t, const std::string& name);

// Loads a table for the maps (TableReadOptions{false}). Empty path = default_table_path().
// A missing file throws std::runtime_error naming the path and how to bake one.
std::shared_ptr<const SkinTable> load_map_table(const std::string& path);
// The same without the spectra (TableReadOptions::load_spectra = false): for the inverse and the
// colours, which never read them (every inverse method, the RGB cache, the MLP's table check).
// Its spectrum calls throw std::logic_error (skin_table.h). lut/default.h5: 17 MB and the time
// of inflating and checksumming them saved.
std::shared_ptr<const SkinTable> load_colour_table(const std::string& path);

struct ParamsCsv {
    CsvTable table;                 // the file as read (echoed in the output)
    std::vector<SkinParams> params; // one per row
    std::vector<double> occlusion;  // one per row (1 when the column is absent)
    bool has_occlusion = false;
};
ParamsCsv read_params_csv(const std::string& path);
// The output CSV text of `skinspace forward`.
std::string forward_csv(const ForwardMap& forward, const ParamsCsv& in, bool spectra);
// The same text from colours (and, when spectra is non-null, n x wavelengths.size() spectra)
// computed elsewhere (the MLP decoder: `skinspace forward --method mlp`); white: CIELAB white.
std::string forward_csv(const ParamsCsv& in, const std::vector<ForwardColor>& colors, const std::vector<double>& wavelengths_nm,
                        const std::vector<float>* spectra, const Eigen::Vector3d& white_xyz);

struct RgbCsv {
    CsvTable table;
    std::vector<float> rgb;  // n x 3, row-major, as read
};
RgbCsv read_rgb_csv(const std::string& path);
// The output CSV text of `skinspace invert`. rgb_working: n x 3 linear sRGB (the input
// converted to kWorkingColorSpace); the r,g,b columns echo in.rgb.
std::string invert_csv(const Inverter& inverter, const RgbCsv& in, const std::vector<float>& rgb_working);
// The same text from results computed elsewhere (one per input row).
std::string results_csv(const RgbCsv& in, const std::vector<InverseResult>& res);

}  // namespace skinspace
