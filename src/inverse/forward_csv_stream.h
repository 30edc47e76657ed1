#pragma once
// `skinspace forward` output written in blocks of rows: the same text as forward_csv
// (inverse/maps_csv.h), but memory is one block's colours, spectra and text (kForwardCsvRows
// rows: ~15 MB with 311 wavelengths) instead of the whole output (3.9 GB of text for 1e6 rows
// with --spectrum). Written under the output policy of core/atomic_file.h (atomic for a file,
// through for a device, FIFO or "-"). Throws std::runtime_error naming the output on a write
// error; a failure leaves no partial file. Thread-safety: as forward_csv.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "inverse/maps_csv.h"

namespace skinspace {

constexpr size_t kForwardCsvRows = 4096;

// Computes rows [begin, end) of the input: end - begin colours and, when `spectra` is non-null,
// (end - begin) x wavelengths unoccluded reflectances, row-major. Called once per block, in order.
using ForwardRows = std::function<void(size_t begin, size_t end, ForwardColor* colors, float* spectra)>;

// Any forward model (the table's interpolation, the MLP decoder) through `rows`; white_xyz: the
// CIELAB white; wavelengths_nm: the spectrum columns (used only when `spectra`).
void write_forward_csv(const ParamsCsv& in, const std::vector<double>& wavelengths_nm, const Eigen::Vector3d& white_xyz,
                       bool spectra, const ForwardRows& rows, const std::string& output);

// The table's interpolation (forward.colors / forward.spectra).
void write_forward_csv(const ForwardMap& forward, const ParamsCsv& in, bool spectra, const std::string& output);

}  // namespace skinspace
