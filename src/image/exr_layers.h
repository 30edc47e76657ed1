#pragma once
// Multi-layer OpenEXR files, read and written in strips of scanlines so that memory stays
// bounded by the strip, not the image (an 8192 x 8192 map file has ~0.9 G samples).
//
// Channels are named "layer.channel" (e.g. "params.melanin", "albedo.R"). Values are float in
// memory; each channel is stored as FLOAT (exact round trip) or HALF. Compression is lossless
// (ZIP by default; NONE, RLE, ZIPS, PIZ also accepted by name).
//
// Writer: the file goes to a temporary beside the output and is renamed into place only by
// commit(); destroying an uncommitted writer (an exception, a failed strip) removes the
// temporary, and so does Ctrl-C (core/atomic_file.h). Strips must be written top to bottom.
// Attributes written: chromaticities (Rec.709 primaries, D65 white: the working linear sRGB
// space), "colorSpace" (the OCIO name of the RGB layers) and any string attributes given
// (provenance: "skinspace:*").
//
// Reader: any data window; channels are converted to float by OpenEXR (HALF, FLOAT, UINT).
// A channel that is absent reads as an error naming the file and listing the channels present.
//
// Thread-safety: one object per thread; OpenEXR's global thread pool (set_exr_threads)
// compresses / decompresses the chunks of a strip in parallel.
// Throws std::runtime_error naming the file for any I/O or format error (truncated file, not
// an EXR, unwritable directory, full disk).
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <half.h>

#include "color/srgb.h"  // kWorkingColorSpace

namespace skinspace {

// Sets OpenEXR's global worker count (0 = none). Called by the CLI with the OpenMP thread count.
void set_exr_threads(int threads);

struct ExrChannelSpec {
    std::string name;
    bool half = false;  // stored as HALF (16-bit float) rather than FLOAT
};

// Pixel window in EXR convention (inclusive max).
struct ExrWindow {
    int min_x = 0, min_y = 0, max_x = -1, max_y = -1;
    int width() const { return max_x - min_x + 1; }
    int height() const { return max_y - min_y + 1; }
};

struct ExrWriteOptions {
    std::string compression = "zip";  // none | rle | zips | zip | piz (all lossless)
    int zip_level = 4;                // 1 (fast) .. 9 (small), for zip / zips
    ExrWindow display_window;         // default: the data window
    std::string color_space = kWorkingColorSpace;
    // chromaticities attribute: rx ry gx gy bx by wx wy (CIE 1931 xy); empty = Rec.709 / D65.
    std::vector<float> chromaticities;
    std::map<std::string, std::string> attributes;  // extra string attributes
    std::map<std::string, float> float_attributes;  // extra float attributes (skinspace:exposure)
};

class LayeredExrWriter {
public:
    // data_window must be non-empty. Opens the temporary (throws naming `path` when its
    // directory is missing or unwritable).
    LayeredExrWriter(const std::string& path, const ExrWindow& data_window,
                     std::vector<ExrChannelSpec> channels, const ExrWriteOptions& options = {});
    ~LayeredExrWriter();
    LayeredExrWriter(const LayeredExrWriter&) = delete;
    LayeredExrWriter& operator=(const LayeredExrWriter&) = delete;

    const std::vector<ExrChannelSpec>& channels() const { return m_channels; }
    int next_row() const { return m_next_row; }  // rows written so far
    // Writes the next `rows` scanlines; planes[c] holds rows x width floats of channel c (in the
    // order of the constructor's channels).
    void write_rows(int rows, const std::vector<const float*>& planes);
    // All rows must have been written. Flushes, fsyncs and renames into place.
    void commit();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    std::vector<ExrChannelSpec> m_channels;
    int m_next_row = 0;
};

class LayeredExrReader {
public:
    explicit LayeredExrReader(const std::string& path);
    ~LayeredExrReader();
    LayeredExrReader(const LayeredExrReader&) = delete;
    LayeredExrReader& operator=(const LayeredExrReader&) = delete;

    const std::string& path() const { return m_path; }
    const ExrWindow& data_window() const { return m_data; }
    const ExrWindow& display_window() const { return m_display; }
    int width() const { return m_data.width(); }
    int height() const { return m_data.height(); }
    const std::vector<std::string>& channel_names() const { return m_names; }
    bool has_channel(const std::string& name) const;
    bool channel_is_half(const std::string& name) const;
    // String attributes (and "colorSpace"); empty when absent.
    std::string attribute(const std::string& name) const;
    std::map<std::string, std::string> string_attributes() const;
    // A float attribute; nullopt when absent or of another type.
    std::optional<float> float_attribute(const std::string& name) const;
    // Reads rows [row0, row0 + rows) (0 = top of the data window) of the named channels into
    // planes[c] (rows x width floats each). Throws naming a missing channel.
    void read_rows(int row0, int rows, const std::vector<std::string>& names,
                   const std::vector<float*>& planes);

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    std::string m_path;
    ExrWindow m_data, m_display;
    std::vector<std::string> m_names;
};

// float -> IEEE half bits (OpenEXR's HALF), round to nearest even; identical to Imath's
// half(float), vectorised with F16C where the CPU has it. `out` holds n 16-bit values.
void floats_to_half(const float* in, Imath::half* out, size_t n);

// True when the file starts with the OpenEXR magic number.
bool is_exr_file(const std::string& path);

}  // namespace skinspace
