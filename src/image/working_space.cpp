#include "image/working_space.h"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace skinspace {

namespace {

// Names under which common configs carry linear Rec.709 / sRGB primaries (ours first; then
// the ACES 1.x studio configs and the OCIO 2 CG config).
const char* const kWorkingSpaceAliases[] = {
    "Linear Rec.709 (sRGB)", "lin_rec709", "Utility - Linear - sRGB", "Utility - Linear - Rec.709",
    "linear_srgb", "lin_srgb", "Linear sRGB"};

std::shared_ptr<ColorSpaceConverter> open_config(const std::string& path) {
    if (!path.empty()) return std::make_shared<ColorSpaceConverter>(path);
    const char* env = std::getenv("OCIO");
    if (env && *env) return std::make_shared<ColorSpaceConverter>(ColorSpaceConverter::from_environment());
    return std::make_shared<ColorSpaceConverter>();
}

}  // namespace

WorkingSpaceConverter::WorkingSpaceConverter(const std::string& config_path, const std::string& source_space)
    : m_converter(open_config(config_path)) {
    m_source = m_converter->canonical_name(source_space);  // throws listing the valid names
    for (const char* name : kWorkingSpaceAliases)
        if (m_converter->has_color_space(name)) {
            m_working = m_converter->canonical_name(name);
            break;
        }
    if (m_working.empty()) {
        std::string tried;
        for (const char* name : kWorkingSpaceAliases) tried += (tried.empty() ? "" : ", ") + std::string(name);
        throw std::runtime_error("the OCIO config " + m_converter->config_path() +
                                 " has no linear Rec.709 colour space (tried: " + tried +
                                 "); add one, or use the shipped config (unset $OCIO, no --ocio-config)");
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

void WorkingSpaceConverter::to_working(float* rgb, size_t n) const { run(rgb, n, m_source, m_working); }
void WorkingSpaceConverter::from_working(float* rgb, size_t n) const { run(rgb, n, m_working, m_source); }

}  // namespace skinspace
