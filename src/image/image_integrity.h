#pragma once
// Structural checks of a PNG / JPEG file made before its pixels are decoded, for damage the
// decoders forgive: libjpeg fills the rows of a JPEG cut short with grey and reports at most a
// warning, and libpng allocates the whole declared image before it finds that the data is not
// there. Thread-safety: a free function reading the file only.
#include <string>

namespace skinspace {

// `format` is the OpenImageIO format name ("png", "jpeg", "tiff"; others are not checked);
// width x height x channels x bytes_per_channel is the decoded size the header declares.
// Throws std::runtime_error naming the path when:
//  - a PNG has no IEND chunk in its last 4 KiB (truncated), or declares more than 1100 decoded
//    bytes per file byte (deflate cannot exceed ~1032:1: the header lies or data is missing);
//  - a TIFF declares more than 8 decoded bytes per file byte (uncompressed, `compression`
//    "none": 8 for a 1-bit image) or more than 5000 (compressed: LZW and deflate stay below);
//  - a JPEG does not start with SOI (FF D8) or has no EOI marker (FF D9) in its last 4 KiB
//    (inside entropy-coded data FF is always followed by 00 or a restart marker, so a cut file
//    has none there).
void check_image_integrity(const std::string& path, const std::string& format, long long width, long long height,
                           int channels, size_t bytes_per_channel, const std::string& compression = "");

}  // namespace skinspace
