#pragma once
// `skinspace forward` output written in blocks of rows: the same text as forward_csv
// (inverse/maps_csv.h), but memory is one block's colours, spectra and text (kForwardCsvRows
// rows: ~15 MB with 311 wavelengths) instead of the whole output (3.9 GB of text for 1e6 rows
// with --spectrum). Written under the output policy of core/atomic_file.h (atomic for a file,
// through for a device, FIFO or "-"). Throws std::runtime_error naming the output on a write
// error; a failure leaves no partial file. Thread-safety: as forward_csv.
#include <cstddef>
#include <string>

#include "inverse/maps_csv.h"

namespace skinspace {

constexpr size_t kForwardCsvRows = 4096;

void write_forward_csv(const ForwardMap& forward, const ParamsCsv& in, bool spectra, const std::string& output);

}  // namespace skinspace
