#pragma once
// ColorSpaceConverter: converts float RGB / RGBA pixel buffers between named colour spaces of an
// OpenColorIO config (OCIO 2.1+), in place, on the CPU.
//
// Config: an explicit path or a name of color/ocio_configs.h ("aces-cg"), else the shipped config/ocio/config.ocio (default_ocio_config_path()).
// from_environment() opens $OCIO instead, for studios that bring their own config. Colour space
// names are the config's names or aliases, e.g. "sRGB - Texture", "Linear Rec.709 (sRGB)"
// (the skinspace working space), "ACEScg", "ACES2065-1", "CIE XYZ-D65", "Display P3".
//
// Pixels: interleaved float, channels 3 (RGB) or 4 (RGBA; alpha passes through unchanged),
// n_pixels * channels floats. Values are not clamped. NaN / Inf pass through the matrices as
// IEEE arithmetic dictates; they never throw.
//
// Thread-safety: construction is not shared; after it, convert() may be called from several
// threads at once (the processor cache is guarded by a mutex; OCIO CPU processors are const and
// reentrant).
// Throws std::runtime_error: when the config cannot be read or fails validation (message names
// the path and OCIO's reason); when a colour space does not exist (names it and lists the valid
// names); when channels is not 3 or 4.
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

namespace skinspace {

// config_dir() + "/ocio/config.ocio"
std::string default_ocio_config_path();

class ColorSpaceConverter {
public:
    // Opens the config at config_path (empty = default_ocio_config_path()).
    explicit ColorSpaceConverter(const std::string& config_path = "");
    // Opens the config named by $OCIO; throws when $OCIO is unset or empty.
    static ColorSpaceConverter from_environment();

    ColorSpaceConverter(ColorSpaceConverter&&) noexcept;
    ColorSpaceConverter& operator=(ColorSpaceConverter&&) noexcept;
    ~ColorSpaceConverter();

    const std::string& config_path() const { return m_config_path; }
    std::vector<std::string> color_space_names() const;
    bool has_color_space(const std::string& name) const;
    // Canonical name of a colour space given by name, alias or role ("scene_linear").
    std::string canonical_name(const std::string& name) const;

    // Converts n_pixels interleaved pixels in place from `src` to `dst`.
    void convert(float* pixels, size_t n_pixels, int channels, const std::string& src,
                 const std::string& dst) const;
    void convert_rgb(float* rgb, size_t n_pixels, const std::string& src,
                     const std::string& dst) const {
        convert(rgb, n_pixels, 3, src, dst);
    }
    void convert_rgba(float* rgba, size_t n_pixels, const std::string& src,
                      const std::string& dst) const {
        convert(rgba, n_pixels, 4, src, dst);
    }

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
    std::string m_config_path;
};

}  // namespace skinspace
