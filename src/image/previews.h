#pragma once
// Preview PNGs of a maps EXR: one 8-bit sRGB PNG per map layer (params.*, fit.*,
// uncertainty.*), the values mapped through a perceptually ordered colour ramp between the
// layer's 1st and 99th percentile, with a colour bar on the right labelled with its low, middle
// and high values. For looking at, not for measuring: the EXR holds the numbers.
// Files: DIR/<layer>.png (e.g. params.melanin.png), written atomically; DIR is created.
// Throws std::runtime_error naming the file on any read / write error.
#include <cstdint>
#include <string>
#include <vector>

namespace skinspace {

// On any failure the previews this call wrote are removed before the exception propagates
// (each is verified by reading it back: libpng reports a full disk on close only sometimes).
void write_map_previews(const std::string& maps_exr, const std::string& dir);

// Creates DIR and checks that it is writable, so a command can fail before its work instead
// of after it. Throws std::runtime_error naming DIR and the OS reason.
void prepare_previews_dir(const std::string& dir);

// An 8-bit RGB PNG (w x h x 3 bytes, interleaved) written atomically; `description` goes into
// its ImageDescription. Throws naming the path.
void write_png_rgb8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb,
                    const std::string& description = "");

}  // namespace skinspace
