#pragma once
// Reading measured reflectance spectra: a CSV with a first column of wavelengths (nm, strictly
// increasing), one column per spectrum (reflectance as a fraction 0-1), optional leading '#'
// comment lines, empty cells = not measured (the layout of core/csv_table.h).
//
// Filling rule, applied per spectrum so that every band of the file grid has a value:
//   * a missing band between two measured bands is interpolated linearly between them;
//   * a missing band before the first (after the last) measured band is held at that first
//     (last) measured value;
//   * colour (ColorMatcher) needs 380-780 nm: where a spectrum's measured range is narrower,
//     380 nm..first measured band and last measured band..780 nm count as held at the end
//     values too (the same hold ColorMatcher applies beyond the file's grid).
// Every fill is described in MeasuredSpectra::notes, one line per spectrum that has any, e.g.
//   "file.csv: spectrum 'A' (column 2): 380-415 nm held at the 415 nm value; 500-510 nm
//    interpolated between 496 and 513 nm"
// Gaps that lie wholly outside 380-780 nm are reported with "(no effect on colour)".
//
// Throws std::runtime_error, message "path:line:column: ..." (1-based, as core/csv_table.h):
// everything read_csv_table refuses (missing file, empty file, non-numeric cell, unsorted or
// duplicate wavelengths, ragged rows); a spectrum with fewer than 2 measured values; a spectrum
// with no measured value inside 380-780 nm (message names the column number and name and the
// measured range). Column numbers count the wavelength column as 1.
// Thread-safety: free function, no shared state.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace skinspace {

struct MeasuredSpectra {
    std::string path;
    std::vector<double> wavelength_nm;        // the file's grid
    std::vector<std::string> names;           // one per spectrum (header names)
    std::vector<std::vector<double>> values;  // values[s][i] at wavelength_nm[i], filled
    std::vector<std::vector<bool>> measured;  // measured[s][i] false where filled
    std::vector<std::string> notes;           // fill report, see above

    size_t size() const { return names.size(); }
    // One spectrum per row (size() x wavelength_nm.size()), for ColorMatcher::xyz.
    Eigen::MatrixXd rows() const;
};

MeasuredSpectra read_spectra_csv(const std::string& path);

}  // namespace skinspace
