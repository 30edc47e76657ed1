#include "color/ocio_convert.h"

#include <OpenColorIO/OpenColorIO.h>

#include <cstdlib>
#include <stdexcept>

#include "color/ocio_configs.h"
#include "core/paths.h"

namespace OCIO = OCIO_NAMESPACE;

namespace skinspace {

struct ColorSpaceConverter::Impl {
    OCIO::ConstConfigRcPtr config;
    mutable std::mutex mutex;
    mutable std::map<std::pair<std::string, std::string>, OCIO::ConstCPUProcessorRcPtr> cache;
};

std::string default_ocio_config_path() { return config_dir() + "/ocio/config.ocio"; }

ColorSpaceConverter::ColorSpaceConverter(const std::string& config_path)
    : m_impl(std::make_unique<Impl>()),
      m_config_path(resolve_ocio_config(config_path)) {
    try {
        m_impl->config = OCIO::Config::CreateFromFile(m_config_path.c_str());
        m_impl->config->validate();
    } catch (const OCIO::Exception& e) {
        throw std::runtime_error("OCIO config '" + m_config_path + "' cannot be used: " + e.what() +
                                 " (check the file, or run `ociocheck --iconfig " + m_config_path +
                                 "`)");
    }
}

ColorSpaceConverter ColorSpaceConverter::from_environment() {
    const char* env = std::getenv("OCIO");
    if (!env || !*env)
        throw std::runtime_error("$OCIO is not set; set it to an OCIO config file or use the "
                                 "shipped config (" + default_ocio_config_path() + ")");
    return ColorSpaceConverter(env);
}

ColorSpaceConverter::ColorSpaceConverter(ColorSpaceConverter&&) noexcept = default;
ColorSpaceConverter& ColorSpaceConverter::operator=(ColorSpaceConverter&&) noexcept = default;
ColorSpaceConverter::~ColorSpaceConverter() = default;

std::vector<std::string> ColorSpaceConverter::color_space_names() const {
    std::vector<std::string> names;
    const auto& cfg = m_impl->config;
    const int n = cfg->getNumColorSpaces(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ALL);
    for (int i = 0; i < n; ++i)
        names.emplace_back(cfg->getColorSpaceNameByIndex(OCIO::SEARCH_REFERENCE_SPACE_ALL,
                                                         OCIO::COLORSPACE_ALL, i));
    return names;
}

bool ColorSpaceConverter::has_color_space(const std::string& name) const {
    return m_impl->config->getColorSpace(name.c_str()) != nullptr;
}

std::string ColorSpaceConverter::canonical_name(const std::string& name) const {
    OCIO::ConstColorSpaceRcPtr cs = m_impl->config->getColorSpace(name.c_str());
    if (!cs) {
        std::string valid;
        for (const std::string& n : color_space_names()) valid += (valid.empty() ? "" : ", ") + ("'" + n + "'");
        throw std::runtime_error("colour space '" + name + "' is not in the OCIO config " +
                                 m_config_path + "; valid: " + valid +
                                 " (roles such as scene_linear and aliases also work)");
    }
    return cs->getName();
}

void ColorSpaceConverter::convert(float* pixels, size_t n_pixels, int channels,
                                  const std::string& src, const std::string& dst) const {
    if (channels != 3 && channels != 4)
        throw std::runtime_error("ColorSpaceConverter::convert: channels = " +
                                 std::to_string(channels) + ", must be 3 (RGB) or 4 (RGBA)");
    const std::string from = canonical_name(src), to = canonical_name(dst);
    if (n_pixels == 0 || from == to) return;

    OCIO::ConstCPUProcessorRcPtr cpu;
    {
        std::lock_guard<std::mutex> lock(m_impl->mutex);
        auto& slot = m_impl->cache[{from, to}];
        if (!slot) {
            try {
                slot = m_impl->config->getProcessor(from.c_str(), to.c_str())
                           ->getOptimizedCPUProcessor(OCIO::BIT_DEPTH_F32, OCIO::BIT_DEPTH_F32,
                                                      OCIO::OPTIMIZATION_DEFAULT);
            } catch (const OCIO::Exception& e) {
                m_impl->cache.erase({from, to});
                throw std::runtime_error("OCIO cannot convert '" + from + "' -> '" + to +
                                         "' with " + m_config_path + ": " + e.what());
            }
        }
        cpu = slot;
    }
    // One row of n_pixels: OCIO's image descriptors take long widths, so very large buffers are
    // processed in chunks to stay within `long` on every platform.
    const size_t chunk = size_t(1) << 30;
    for (size_t start = 0; start < n_pixels; start += chunk) {
        const size_t count = std::min(chunk, n_pixels - start);
        OCIO::PackedImageDesc desc(pixels + start * size_t(channels), long(count), 1, channels);
        cpu->apply(desc);
    }
}

}  // namespace skinspace
