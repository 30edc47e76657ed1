#pragma once
// WorkingSpaceConverter: image pixels between a user's colour space and the working space of
// the maps (linear Rec.709 primaries, D65 white: "Linear Rec.709 (sRGB)"), by OCIO.
//
// Config: `config_path` if given, else $OCIO if set, else the shipped config/ocio/config.ocio.
// In a studio config the working space is found under one of its common names
// (kWorkingSpaceAliases); a config with none of them is an error that says so.
// A colour-space name that the config lacks is an error listing the valid names.
// Thread-safety: convert calls are const and may run concurrently; each splits its pixels
// over OpenMP threads.
#include <memory>
#include <string>

#include "color/ocio_convert.h"
#include "color/srgb.h"  // kWorkingColorSpace

namespace skinspace {

class WorkingSpaceConverter {
public:
    WorkingSpaceConverter(const std::string& config_path, const std::string& source_space);

    const std::string& config_path() const { return m_converter->config_path(); }
    const std::string& source_name() const { return m_source; }    // canonical, in the config
    const std::string& working_name() const { return m_working; }  // in the config
    bool identity() const { return m_source == m_working; }
    // In place, n interleaved RGB pixels.
    void to_working(float* rgb, size_t n) const;
    void from_working(float* rgb, size_t n) const;

private:
    void run(float* rgb, size_t n, const std::string& from, const std::string& to) const;
    std::shared_ptr<ColorSpaceConverter> m_converter;
    std::string m_source, m_working;
};

}  // namespace skinspace
