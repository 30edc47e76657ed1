#include "image/working_space.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

#include <Eigen/LU>

#include "image/color_tags.h"

namespace skinspace {

namespace {

// Names under which common configs carry linear Rec.709 / sRGB primaries (ours first; then
// the ACES 1.x studio configs and the OCIO 2 CG config).
const char* const kWorkingSpaceAliases[] = {
    "Linear Rec.709 (sRGB)", "lin_rec709", "Utility - Linear - sRGB", "Utility - Linear - Rec.709",
    "linear_srgb", "lin_srgb", "Linear sRGB"};

}  // namespace

std::shared_ptr<ColorSpaceConverter> open_working_config(const std::string& path) {
    if (!path.empty()) return std::make_shared<ColorSpaceConverter>(path);
    const char* env = std::getenv("OCIO");
    if (env && *env) return std::make_shared<ColorSpaceConverter>(ColorSpaceConverter::from_environment());
    return std::make_shared<ColorSpaceConverter>();
}

WorkingSpaceConverter::WorkingSpaceConverter(const std::string& config_path, const std::string& source_space)
    : WorkingSpaceConverter(open_working_config(config_path), source_space) {}

WorkingSpaceConverter::WorkingSpaceConverter(std::shared_ptr<ColorSpaceConverter> config, const std::string& source_space)
    : m_converter(std::move(config)) {
    m_source = m_converter->canonical_name(source_space);  // throws listing the valid names
    for (const char* name : kWorkingSpaceAliases)
        if (m_converter->has_color_space(name)) {
            m_working = m_converter->canonical_name(name);
            break;
        }
    // A studio config without any of those names: go through its interchange role, whose
    // primaries OCIO 2 fixes (ACES2065-1 / CIE XYZ D65), and our own matrix from there.
    if (m_working.empty()) {
        const char* roles[] = {"aces_interchange", "cie_xyz_d65_interchange"};
        for (const char* role : roles) {
            if (!m_converter->has_color_space(role)) continue;
            m_working = m_converter->canonical_name(role);
            const Eigen::Matrix3d m = std::string(role) == "aces_interchange"
                                          ? chromaticities_to_working_matrix(kAcesAp0Chromaticities)
                                          : xyz_d65_to_working_matrix();
            m_to_rec709 = m.cast<float>();
            m_from_rec709 = m.inverse().cast<float>();
            m_via_interchange = true;
            break;
        }
    }
    if (m_working.empty()) {
        std::string tried;
        for (const char* name : kWorkingSpaceAliases) tried += (tried.empty() ? "" : ", ") + std::string(name);
        throw std::runtime_error("the OCIO config " + m_converter->config_path() +
                                 " has no linear Rec.709 colour space (tried: " + tried +
                                 ") and no aces_interchange or cie_xyz_d65_interchange role; add one, or use the "
                                 "shipped config (unset $OCIO, no --ocio-config)");
    }
}

void WorkingSpaceConverter::run(float* rgb, size_t n, const std::string& from, const std::string& to) const {
    if (from == to || n == 0) return;
    // OCIO's CPU processor is single-threaded per call and safe to share: split the pixels.
    // The first chunk runs here, outside the parallel loop: it builds (and caches) the
    // processor, and any OCIO error is thrown from this thread rather than inside OpenMP.
    const long chunk = 1 << 16;
    const long chunks = long((n + size_t(chunk) - 1) / size_t(chunk));
    m_converter->convert_rgb(rgb, std::min(size_t(chunk), n), from, to);
#pragma omp parallel for schedule(static)
    for (long c = 1; c < chunks; ++c) {
        const size_t start = size_t(c) * size_t(chunk);
        m_converter->convert_rgb(rgb + 3 * start, std::min(size_t(chunk), n - start), from, to);
    }
}

void WorkingSpaceConverter::to_working(float* rgb, size_t n) const {
    run(rgb, n, m_source, m_working);
    if (m_via_interchange) apply_matrix(m_to_rec709, rgb, n);
}
void WorkingSpaceConverter::from_working(float* rgb, size_t n) const {
    if (m_via_interchange) apply_matrix(m_from_rec709, rgb, n);
    run(rgb, n, m_working, m_source);
}

}  // namespace skinspace
