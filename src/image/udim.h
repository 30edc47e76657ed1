#pragma once
// Tile and batch patterns of the texture commands (invert, reconstruct, edit): one call over
// many files, so the table, cache and lattice load once.
//
// Input patterns (expand_inputs), each matched against the files of its directory:
//   <UDIM>      a 4-digit UDIM number 1001..9999 (face.<UDIM>.exr -> face.1001.exr, ...)
//   <UVTILE>    Mari / RenderMan u<U>_v<V> tiles, 1-based (face.<UVTILE>.exr -> face.u1_v1.exr)
//   %0Nd, %d    an N-digit (or any-length) frame or tile number
//   ####        as many digits as there are '#'
// A pattern that matches no file is an error naming it and its directory. Plain paths pass
// through unchanged (their existence is checked by the reader). Results keep the argument order;
// a pattern's matches are sorted by tile number. A file named twice is an error.
//
// Outputs (output_path): the output argument may carry the same token as its input's pattern
// (replaced by the tile's value: maps.<UDIM>.exr), "{stem}" (the input's file name without its
// last extension) and "{tile}", or be a directory (an existing one, or a path ending in '/'),
// which gets "<stem><default_suffix>". With several inputs an output that would give them all
// the same name is an error saying which form to use; so are two inputs mapping to one output.
// Pure functions apart from the directory listing and output_paths creating an output folder
// given with a trailing '/'; thread-safe.
#include <string>
#include <vector>

namespace skinspace {

struct BatchInput {
    std::string path;     // the file
    std::string pattern;  // the argument it came from (== path for a plain path)
    std::string token;    // the pattern token it matched ("<UDIM>", "%04d", ...; "" for a plain path)
    std::string tile;     // the token's value in this file ("1001", "u1_v2"; "" for a plain path)
};

// True when `arg` contains a tile token.
bool has_tile_pattern(const std::string& arg);

std::vector<BatchInput> expand_inputs(const std::vector<std::string>& args);

// Output path of `in` for the output argument `output`; `batch` = more than one input in the
// call. default_suffix, e.g. "_maps.exr", names files written into a directory.
std::string output_path(const std::string& output, const BatchInput& in, bool batch, const std::string& default_suffix);

// All outputs at once, checked: distinct, and none equal to an input.
std::vector<std::string> output_paths(const std::string& output, const std::vector<BatchInput>& inputs,
                                      const std::string& default_suffix);

}  // namespace skinspace
