#pragma once
// RgbImageReader: the colour image an artist hands in, read in strips of rows as float RGB.
//
// Formats: OpenEXR (by magic number; HALF / FLOAT / UINT channels, any data window, RGB or
// RGBA, a layer chosen by name) through OpenEXR; PNG 8/16-bit, JPEG, TIFF 8/16/32-bit and
// anything else OpenImageIO opens, through OpenImageIO. Integer pixels are normalised to
// [0, 1]; alpha is ignored and never premultiplied into the colour.
//
// Channels: EXR takes "<layer>.R/G/B" (layer "" = the plain R, G, B; when there is none and
// exactly one layer has R, G, B, that layer). Other formats take channels 0-2 of a 3- or
// 4-channel image. A single-channel (grey) or 2-channel image is an error naming the file and
// the channel count: skin inversion needs colour.
//
// Colour space: default_color_space() is what the pixels are assumed to be in when the user
// names none: EXR and floating-point TIFF -> "Linear Rec.709 (sRGB)" (scene-linear); 8/16-bit
// integer files -> "sRGB - Texture". The reader does not convert; the caller runs OCIO.
//
// Thread-safety: one reader per thread. Throws std::runtime_error naming the file for a
// missing, unreadable, truncated or unsupported file, a missing layer (listing the layers
// present), a zero-size image or too few channels.
#include <memory>
#include <string>
#include <vector>

#include "image/exr_layers.h"

namespace skinspace {

class RgbImageReader {
public:
    virtual ~RgbImageReader() = default;
    int width() const { return m_width; }
    int height() const { return m_height; }
    const std::string& path() const { return m_path; }
    const std::string& format() const { return m_format; }  // "exr", "png", "jpeg", "tiff", ...
    const std::string& default_color_space() const { return m_default_space; }
    // True when every pixel value is exactly representable as a 16-bit float (HALF EXR
    // channels, 8-bit integer files), so storing the colour as HALF loses nothing.
    bool half_exact() const { return m_half_exact; }
    // 8 for 8-bit integer files (PNG, JPEG, TIFF), 16 / 32 likewise; 0 for floating point.
    int integer_bits() const { return m_integer_bits; }
    // Reads rows [row0, row0 + rows) into rgb (rows x width x 3 floats, interleaved).
    virtual void read_rows(int row0, int rows, float* rgb) = 0;
    // Where the pixels sit (EXR data and display windows; other formats: at (0, 0), display =
    // data), so outputs keep an input's shifted or cropped window.
    const ExrWindow& data_window() const { return m_data; }
    const ExrWindow& display_window() const { return m_display; }

protected:
    ExrWindow m_data, m_display;
    int m_width = 0, m_height = 0;
    std::string m_path, m_format, m_default_space;
    bool m_half_exact = false;
    int m_integer_bits = 0;
};

// Opens `path`; `layer` selects the EXR layer (ignored for other formats).
std::unique_ptr<RgbImageReader> open_rgb_image(const std::string& path, const std::string& layer = "");

// Opens and closes `path`: throws exactly what open_rgb_image would (for early checks).
void check_rgb_image(const std::string& path, const std::string& layer = "");

// Reads a single-channel weight image (a mask): channel 0 (the luminance-like first channel;
// for RGB(A) images the mean of R, G, B) as floats in [0, 1] after normalisation; rows x width.
// Throws when its size differs from width x height (naming both sizes).
std::vector<float> read_mask_image(const std::string& path, int width, int height);

}  // namespace skinspace
