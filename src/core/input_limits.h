#pragma once
// Every input's size bound, in one place, checked before anything is allocated for it.
//
//   kind        default     environment variable (MiB; raises or lowers the bound)
//   csv         1024 MiB    SKINSPACE_MAX_CSV_MB      spectra, parameter and colour CSVs
//   toml          16 MiB    SKINSPACE_MAX_TOML_MB     model and bake configs
//   table      16384 MiB    SKINSPACE_MAX_TABLE_MB    HDF5 tables, bake shards and checkpoints
//   cache       8192 MiB    SKINSPACE_MAX_CACHE_MB    RGB caches (<table>.cache)
//   weights      512 MiB    SKINSPACE_MAX_WEIGHTS_MB  MLP weights
//   image      65536 MiB    SKINSPACE_MAX_IMAGE_MB    image files (EXR, PNG, JPEG, TIFF)
// and, for images, the size their header declares (checked before any decode allocation):
//   image pixels  1024 Mpx  SKINSPACE_MAX_IMAGE_MPIXELS  (32768 x 32768; an 8K face is 67 Mpx)
// The defaults are far above what the shipped tables and a 16K texture need and below what a
// machine can hold; a value in the environment that is not a positive number is an error.
//
// Regular files are checked with stat() before they are opened. Inputs that are not regular
// (a FIFO, a pipe, "-" = stdin, a character device such as /dev/zero) can be read only as
// streams: text kinds are read in chunks up to the bound, and a NUL byte (never part of CSV or
// TOML text) stops the read at once, so `/dev/zero` fails within the first chunk. A named FIFO
// is opened without blocking: one with no writer yet reads as empty (an error), instead of a
// hang. Binary kinds (tables, caches, weights, images) must be regular files: their readers
// seek.
//
// Thread-safety: free functions; they read the environment and the file system only.
#include <cstdint>
#include <string>

namespace skinspace {

enum class InputKind { csv, toml, table, cache, weights, image };

const char* input_kind_name(InputKind kind);      // "CSV", "TOML", "table", ...
const char* input_limit_variable(InputKind kind); // "SKINSPACE_MAX_CSV_MB", ...
uint64_t input_limit_bytes(InputKind kind);       // the bound in force (environment applied)

// Checks, without opening it, that `path` exists, is a regular file (through links) and is no
// larger than the bound for `kind`. Throws std::runtime_error naming the path, the size, the
// bound and the variable that raises it (or why a non-regular file cannot be read).
void check_input_file(const std::string& path, InputKind kind);

// Reads a whole text input ("-" = stdin) within the bound for `kind` (see above). Throws
// std::runtime_error naming the path on a missing file, an over-long or NUL-containing input,
// or a read error.
std::string read_input_text(const std::string& path, InputKind kind);

// Reads a whole binary input (a regular file, check_input_file first). Throws as above.
std::string read_input_binary(const std::string& path, InputKind kind);

// Checks the size an image declares (before its pixels are allocated): width, height >= 1 and
// width * height within SKINSPACE_MAX_IMAGE_MPIXELS. Throws naming the path and both sizes.
void check_image_dimensions(const std::string& path, long long width, long long height);

}  // namespace skinspace
