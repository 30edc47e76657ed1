#pragma once
// WorkingSpaceConverter: image pixels between a user's colour space and the working space of
// the maps (linear Rec.709 primaries, D65 white: "Linear Rec.709 (sRGB)"), by OCIO.
//
// Config: `config_path` if given, else $OCIO if set, else the shipped config/ocio/config.ocio.
// In a studio config the working space is found under one of its common names
// (kWorkingSpaceAliases); a config with none of them is reached through its aces_interchange
// (or cie_xyz_d65_interchange) role and a fixed matrix from those primaries to linear Rec.709
// (Bradford adaptation to D65, as the shipped configs); a config with neither is an error.
// A colour-space name that the config lacks is an error listing the valid names.
// Thread-safety: convert calls are const and may run concurrently; each splits its pixels
// over OpenMP threads.
#include <memory>
#include <string>

#include <Eigen/Core>

#include "color/ocio_convert.h"
#include "color/srgb.h"  // kWorkingColorSpace

namespace skinspace {

// The config a WorkingSpaceConverter opens for `config_path` ("" = $OCIO, else the shipped one).
std::shared_ptr<ColorSpaceConverter> open_working_config(const std::string& config_path);

class WorkingSpaceConverter {
public:
    WorkingSpaceConverter(const std::string& config_path, const std::string& source_space);
    WorkingSpaceConverter(std::shared_ptr<ColorSpaceConverter> config, const std::string& source_space);

    const std::string& config_path() const { return m_converter->config_path(); }
    const std::string& source_name() const { return m_source; }    // canonical, in the config
    const std::string& working_name() const { return m_working; }  // in the config
    bool identity() const { return m_source == m_working && !m_via_interchange; }
    const ColorSpaceConverter& config() const { return *m_converter; }
    // In place, n interleaved RGB pixels.
    void to_working(float* rgb, size_t n) const;
    void from_working(float* rgb, size_t n) const;

private:
    void run(float* rgb, size_t n, const std::string& from, const std::string& to) const;
    std::shared_ptr<ColorSpaceConverter> m_converter;
    std::string m_source, m_working;
    // Set when the config has no linear Rec.709 space: m_working is its interchange space and
    // m_to_rec709 takes that to linear Rec.709 (m_from_rec709 back).
    bool m_via_interchange = false;
    Eigen::Matrix3f m_to_rec709 = Eigen::Matrix3f::Identity(), m_from_rec709 = Eigen::Matrix3f::Identity();
};

}  // namespace skinspace
