#pragma once
// The table file: self-describing HDF5 (readable with h5py / MATLAB), layout in lut/README.md.
//
// Integrity: every dataset carries an FNV-1a 64 checksum attribute of its bytes, and the root
// carries one over all provenance attributes. read_table verifies each and throws
// std::runtime_error naming the file and the dataset (or "attributes") that fails, so a
// bit-flipped or truncated file is refused with a clear message, never read as numbers.
// Format: root attribute format = "skinspace-table", format_version = kTableFormatVersion; a
// mismatch is refused with the versions and what to do (re-bake or upgrade).
//
// Writes are atomic (temporary file + rename). Not thread-safe: HDF5 is serialised here
// (one table I/O at a time per process).
#include <array>
#include <cstdint>
#include <string>

#include "table/skin_table.h"

namespace skinspace {

constexpr int kTableFormatVersion = 1;

// Standard errors are stored as 8-bit log codes: 0 = exactly 0, else
// se = 10^(kStderrLog10Min + (code - 1) * kStderrLog10Step): 1e-8 .. 1 in steps of 7.5 %.
constexpr double kStderrLog10Min = -8.0;
constexpr double kStderrLog10Step = 8.0 / 254.0;
uint8_t encode_stderr(float se);
float decode_stderr(uint8_t code);

void write_table(const SkinTable& table, const std::string& path);

// What read_table reads. A dataset that is skipped is not read at all (its checksum is then
// not verified either: verify_table / `skinspace info` check every one); every dataset that is
// read is verified as always.
struct TableReadOptions {
    bool load_stderr = true;  // the maps never need it; skipping saves time and memory
    // The spectra (PCA mean, basis and coefficients, or the full reflectance). The inverse and
    // the colours need none of them: without them (SkinTable::spectra_loaded false) the table
    // holds the grid, wavelengths, node colours and provenance, table_identity() is the same,
    // and asking it for a spectrum throws std::logic_error. On lut/default.h5 it skips 17 MB of
    // coefficients (one colour through `skinspace invert --rgb-csv`: tools/bench/cli_startup_tool).
    bool load_spectra = true;
    // When given, the standard-error codes are read and verified whether or not load_stderr
    // decodes them, and counted here: (*stderr_code_counts)[c] = how many values carry code c
    // (decode_stderr(c) is the value, increasing with c). What `skinspace info` summarises
    // without 4 bytes a value decoded (lut/default.h5: 67M values, 267 MB as floats).
    std::array<uint64_t, 256>* stderr_code_counts = nullptr;
};
SkinTable read_table(const std::string& path, const TableReadOptions& options = {});

// table_identity() of the table at `path`, reading only what it hashes: the provenance, the
// grid, the wavelengths and the node XYZ, each verified as read_table does (the other datasets
// are not read: verify_table checks them). What `skinspace --version` prints: ~0.05 s on
// lut/default.h5 instead of 2.5 s and 557 MB for a full read. Throws as read_table.
uint64_t read_table_identity(const std::string& path);

// Verifies every checksum without keeping the data; returns "" when intact, else the problem.
std::string verify_table(const std::string& path);

}  // namespace skinspace
