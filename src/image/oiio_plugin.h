#pragma once
// The part of skinspace that needs OpenImageIO (PNG / JPEG / TIFF input, PNG previews, ICC /
// EXIF colour tags) lives in a plugin, libskinspace_oiio.so, loaded on first use.
//
// Why. OpenImageIO 2.4 as Debian builds it pulls ~260 shared libraries (OpenVDB, GDAL, ...):
// linked into the CLI, every start paid 0.55 s and 131 MB of resident memory before any work
// (measured: an empty main() linked with it vs without), even `skinspace --help` or a
// one-colour `invert --rgb-csv`. Behind dlopen, only the commands that read or write a
// non-EXR image pay it, once.
//
// Where it is looked for, first found wins:
//   1. $SKINSPACE_OIIO_PLUGIN (a file path);
//   2. beside the file holding this code (the executable, or the Python extension module),
//      then <dir>/<libdir>/skinspace/ for each folder above it (an install prefix);
//   3. the build tree's copy and the install prefix's (<libdir>/skinspace/), compiled in.
// A missing or incompatible plugin is a std::runtime_error naming the paths tried.
//
// The plugin is built from the same sources and compiler as the library; the interface is
// C++ (std::string, exceptions) and versioned by kOiioPluginAbi.
// Thread-safety: oiio_plugin() loads once (thread-safe) and the table is immutable; an
// OiioImage is used by one thread at a time.
#include <cstdint>
#include <memory>
#include <string>

namespace skinspace {

constexpr int kOiioPluginAbi = 1;

// An image opened by OpenImageIO, pixels not yet decoded.
class OiioImage {
public:
    virtual ~OiioImage() = default;
    int width = 0, height = 0, channels = 0;
    std::string format_name;  // OIIO's: "png", "jpeg", "tiff"
    bool is_float = false;    // FLOAT / HALF / DOUBLE pixels
    int integer_bits = 0;     // 8 / 16 / 32 for integer pixels, 0 for floating point
    // Rows [row0, row0 + rows) as floats, `channels` per pixel (0 .. channels - 1); throws
    // naming the file and rows for a damaged file.
    virtual void read_channels(int row0, int rows, int channels, float* out) = 0;
};

struct OiioColorTag {
    std::string name;    // "" = none
    std::string origin;  // "oiio:ColorSpace (file metadata)", "ICC profile", "EXIF ColorSpace"
};

struct OiioPlugin {
    int abi = 0;
    const char* oiio_version = "";
    // Opens `path` with OIIO's `format` reader ("png", "jpeg", "tiff"), checks the declared size
    // (check_image_dimensions), its integrity (check_image_integrity) and >= min_channels.
    // Throws std::runtime_error naming the file.
    std::unique_ptr<OiioImage> (*open)(const std::string& path, const std::string& format, int min_channels) = nullptr;
    // The file's colour tag (oiio:ColorSpace, ICC profile description, EXIF ColorSpace); none
    // when OIIO cannot open it (the reader reports that with its own message).
    OiioColorTag (*color_tag)(const std::string& path) = nullptr;
    // Writes an 8-bit RGB PNG to `path` (a .png name) and reads it back; "" on success, else why.
    std::string (*write_png8)(const std::string& path, int width, int height, const uint8_t* rgb,
                              const std::string& description) = nullptr;
};

const OiioPlugin& oiio_plugin();

}  // namespace skinspace
