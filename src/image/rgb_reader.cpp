#include "image/rgb_reader.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <cmath>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <set>
#include <stdexcept>


#include "core/input_limits.h"
#include "image/exr_layers.h"
#include "image/oiio_plugin.h"

namespace skinspace {

namespace {

constexpr const char* kLinear = kWorkingColorSpace;
constexpr const char* kTexture = "sRGB - Texture";

void require_readable(const std::string& path) {
    check_input_file(path, InputKind::image);  // regular and bounded; never opens a FIFO
}

class ExrRgbReader final : public RgbImageReader {
public:
    ExrRgbReader(const std::string& path, const std::string& layer) : m_file(path) {
        m_path = path;
        m_format = "exr";
        m_default_space = kLinear;
        m_width = m_file.width();
        m_height = m_file.height();
        m_data = m_file.data_window();
        m_display = m_file.display_window();
        const auto& names = m_file.channel_names();
        auto has_rgb = [&](const std::string& prefix) {
            return m_file.has_channel(prefix + "R") && m_file.has_channel(prefix + "G") && m_file.has_channel(prefix + "B");
        };
        std::set<std::string> layers;  // layers with R, G, B
        for (const auto& n : names) {
            const auto dot = n.rfind('.');
            const std::string prefix = dot == std::string::npos ? "" : n.substr(0, dot + 1);
            if (has_rgb(prefix)) layers.insert(prefix.empty() ? "" : prefix.substr(0, prefix.size() - 1));
        }
        auto list = [&]() {
            std::string s;
            for (const auto& l : layers) s += (s.empty() ? "" : ", ") + (l.empty() ? std::string("(default R,G,B)") : l);
            return s.empty() ? std::string("none") : s;
        };
        std::string prefix;
        if (!layer.empty()) {
            if (!layers.count(layer))
                throw std::runtime_error("'" + path + "' has no layer '" + layer + "' with R, G, B channels (layers with R, G, B: " +
                                         list() + ")");
            prefix = layer + ".";
        } else if (layers.count("")) {
            prefix = "";
        } else if (layers.size() == 1) {
            prefix = *layers.begin() + ".";
        } else {
            std::string chans;
            for (const auto& n : names) chans += (chans.empty() ? "" : ", ") + n;
            throw std::runtime_error("'" + path + "' has " + (layers.empty() ? "no R, G, B channels (channels: " + chans + ")" :
                                                               "several RGB layers (" + list() + "); choose one with --layer") +
                                     "; skin inversion needs a colour image");
        }
        m_channels = {prefix + "R", prefix + "G", prefix + "B"};
        m_half_exact = m_file.channel_is_half(m_channels[0]) && m_file.channel_is_half(m_channels[1]) &&
                       m_file.channel_is_half(m_channels[2]);
    }

    void read_rows(int row0, int rows, float* rgb) override {
        const size_t n = size_t(rows) * size_t(m_width);
        m_planes.resize(3 * n);
        m_file.read_rows(row0, rows, m_channels, {m_planes.data(), m_planes.data() + n, m_planes.data() + 2 * n});
#pragma omp parallel for schedule(static)
        for (size_t i = 0; i < n; ++i) {
            rgb[3 * i] = m_planes[i];
            rgb[3 * i + 1] = m_planes[n + i];
            rgb[3 * i + 2] = m_planes[2 * n + i];
        }
    }

private:
    LayeredExrReader m_file;
    std::vector<std::string> m_channels;
    std::vector<float> m_planes;
};

class OiioRgbReader final : public RgbImageReader {
public:
    OiioRgbReader(const std::string& path, int min_channels) {
        m_path = path;
        // Only the PNG, JPEG or TIFF reader, chosen by the extension alone. Given a file name,
        // OpenImageIO probes every format it has when the extension's reader refuses the file,
        // and some readers (WebP) decode the whole image on open: minutes for a 1 KB damaged
        // file declaring 16k x 16k pixels (found by the image_input fuzz target).
        std::string ext = std::filesystem::path(path).extension().string();
        for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
        const std::string format = ext == ".png" ? "png"
                                   : ext == ".jpg" || ext == ".jpeg" ? "jpeg"
                                   : ext == ".tif" || ext == ".tiff" ? "tiff"
                                                                     : "";
        if (ext == ".exr")  // EXR files reach this reader only without the EXR magic number
            throw std::runtime_error("cannot read image '" + path +
                                     "': it has no OpenEXR magic number (damaged, or another format named .exr)");
        if (format.empty())
            throw std::runtime_error("cannot read image '" + path + "': " +
                                     (ext.empty() ? std::string("no file extension") : "extension '" + ext + "' is not supported") +
                                     "; give an EXR, PNG, JPEG or TIFF file (.exr, .png, .jpg / .jpeg, .tif / .tiff)");
        m_in = oiio_plugin().open(path, format, min_channels);  // checks size, integrity, channels
        m_width = m_in->width;
        m_height = m_in->height;
        m_channels = m_in->channels;
        m_data = m_display = ExrWindow{0, 0, m_width - 1, m_height - 1};
        m_format = m_in->format_name;
        m_default_space = m_in->is_float ? kLinear : kTexture;
        m_integer_bits = m_in->integer_bits;
    }
    int channels() const { return m_channels; }
    // Reads rows into `out` with `channels` floats per pixel (channels 0 .. channels - 1).
    void read_channels(int row0, int rows, int channels, float* out) { m_in->read_channels(row0, rows, channels, out); }
    void read_rows(int row0, int rows, float* rgb) override { read_channels(row0, rows, 3, rgb); }

private:
    std::unique_ptr<OiioImage> m_in;
    int m_channels = 0;
};

}  // namespace

std::unique_ptr<RgbImageReader> open_rgb_image(const std::string& path, const std::string& layer) {
    require_readable(path);
    if (is_exr_file(path)) return std::make_unique<ExrRgbReader>(path, layer);
    return std::make_unique<OiioRgbReader>(path, 3);
}

void check_rgb_image(const std::string& path, const std::string& layer) { open_rgb_image(path, layer); }

std::vector<float> read_mask_image(const std::string& path, int width, int height) {
    require_readable(path);
    std::vector<float> mask;
    int w = 0, h = 0;
    if (is_exr_file(path)) {
        LayeredExrReader exr(path);
        w = exr.width();
        h = exr.height();
        if (w != width || h != height)
            throw std::runtime_error("mask '" + path + "' is " + std::to_string(w) + " x " + std::to_string(h) +
                                     " pixels but the image is " + std::to_string(width) + " x " + std::to_string(height) +
                                     "; give a mask of the same size");
        std::string name;
        for (const char* c : {"Y", "A", "R", "mask"})
            if (exr.has_channel(c)) {
                name = c;
                break;
            }
        if (name.empty()) name = exr.channel_names().front();
        mask.resize(size_t(w) * size_t(h));
        exr.read_rows(0, h, {name}, {mask.data()});
    } else {
        OiioRgbReader in(path, 1);
        w = in.width();
        h = in.height();
        if (w != width || h != height)
            throw std::runtime_error("mask '" + path + "' is " + std::to_string(w) + " x " + std::to_string(h) +
                                     " pixels but the image is " + std::to_string(width) + " x " + std::to_string(height) +
                                     "; give a mask of the same size");
        const int c = in.channels() >= 3 ? 3 : 1;
        mask.resize(size_t(w) * size_t(h));
        // In strips: a 27 Mpx RGB mask read whole would take a 324 MB float copy first.
        constexpr int kStripRows = 256;
        std::vector<float> px(size_t(w) * size_t(std::min(h, kStripRows)) * size_t(c));
        for (int row0 = 0; row0 < h; row0 += kStripRows) {
            const int rows = std::min(kStripRows, h - row0);
            in.read_channels(row0, rows, c, px.data());
            float* dst = mask.data() + size_t(row0) * size_t(w);
            const size_t n = size_t(rows) * size_t(w);
            for (size_t i = 0; i < n; ++i) dst[i] = c == 3 ? (px[3 * i] + px[3 * i + 1] + px[3 * i + 2]) / 3.0f : px[i];
        }
    }
    for (float& m : mask) m = std::isfinite(m) ? std::clamp(m, 0.0f, 1.0f) : 0.0f;
    return mask;
}

}  // namespace skinspace
