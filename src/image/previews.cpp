#include "image/previews.h"

#include <cstdio>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>


#include "core/atomic_file.h"
#include "image/exr_layers.h"
#include "image/oiio_plugin.h"

namespace skinspace {

namespace {

// Colour ramp: anchors in linear RGB, dark blue-violet through teal and green to yellow, so
// that lightness rises monotonically (readable in greyscale too).
constexpr std::array<std::array<float, 3>, 5> kRamp = {{{0.012f, 0.004f, 0.060f},
                                                         {0.040f, 0.050f, 0.280f},
                                                         {0.015f, 0.260f, 0.260f},
                                                         {0.180f, 0.560f, 0.090f},
                                                         {0.950f, 0.780f, 0.020f}}};

std::array<float, 3> ramp(float t) {
    t = std::clamp(std::isfinite(t) ? t : 0.0f, 0.0f, 1.0f) * float(kRamp.size() - 1);
    const int i = std::min(int(t), int(kRamp.size()) - 2);
    const float f = t - float(i);
    std::array<float, 3> c{};
    for (int k = 0; k < 3; ++k) c[k] = kRamp[i][k] * (1 - f) + kRamp[i + 1][k] * f;
    return c;
}

uint8_t encode_srgb(float v) {
    v = std::clamp(v, 0.0f, 1.0f);
    const float e = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.0f / 2.4f) - 0.055f;
    return uint8_t(std::lround(e * 255.0f));
}

// A 5 x 7 pixel font for the colour-bar labels: digits, '.', '-', 'e', '+'. Each glyph is 7
// rows of 5 bits (bit 4 = leftmost column).
const char* const kGlyphChars = "0123456789.-e+";
constexpr uint8_t kGlyphs[14][7] = {
    {14, 17, 19, 21, 25, 17, 14}, {4, 12, 4, 4, 4, 4, 14},   {14, 17, 1, 2, 4, 8, 31},   {31, 2, 4, 2, 1, 17, 14},
    {2, 6, 10, 18, 31, 2, 2},     {31, 16, 30, 1, 1, 17, 14}, {6, 8, 16, 30, 17, 17, 14}, {31, 1, 2, 4, 8, 8, 8},
    {14, 17, 17, 14, 17, 17, 14}, {14, 17, 17, 15, 1, 2, 12}, {0, 0, 0, 0, 0, 12, 12},    {0, 0, 0, 31, 0, 0, 0},
    {0, 0, 14, 17, 31, 16, 14},   {0, 4, 4, 31, 4, 4, 0}};

void draw_text(std::vector<uint8_t>& img, int width, int height, int x0, int y0, const std::string& text, int scale) {
    int x = x0;
    for (char ch : text) {
        const char* pos = std::strchr(kGlyphChars, ch);
        if (pos && ch) {
            const auto& g = kGlyphs[pos - kGlyphChars];
            for (int r = 0; r < 7; ++r)
                for (int c = 0; c < 5; ++c)
                    if (g[r] & (16 >> c))
                        for (int dy = 0; dy < scale; ++dy)
                            for (int dx = 0; dx < scale; ++dx) {
                                const int px = x + c * scale + dx, py = y0 + r * scale + dy;
                                if (px < 0 || py < 0 || px >= width || py >= height) continue;
                                for (int k = 0; k < 3; ++k) img[(size_t(py) * size_t(width) + size_t(px)) * 3 + size_t(k)] = 255;
                            }
        }
        x += 6 * scale;
    }
}

std::string label(double v) {
    char buf[32];
    const double a = std::fabs(v);
    if (a != 0 && (a < 0.01 || a >= 10000)) std::snprintf(buf, sizeof buf, "%.2e", v);
    else if (a < 1) std::snprintf(buf, sizeof buf, "%.3f", v);
    else std::snprintf(buf, sizeof buf, "%.1f", v);
    return buf;
}

}  // namespace

void write_png_rgb8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb,
                    const std::string& description) {
    write_atomically(path, [&](const std::string& tmp) {
        // OIIO picks the format from the extension: give the temporary a .png name.
        const std::string tmp_png = tmp + ".png";
        const std::string why = oiio_plugin().write_png8(tmp_png, width, height, rgb.data(), description);
        if (!why.empty()) {
            std::remove(tmp_png.c_str());
            throw std::runtime_error("cannot write '" + path + "': " + why);
        }
        std::filesystem::rename(tmp_png, tmp);
    });
}

void write_map_previews_into(const std::string& maps_exr, const std::string& dir, std::vector<std::string>& written);

void prepare_previews_dir(const std::string& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw std::runtime_error("cannot create the preview directory '" + dir + "': " + ec.message());
    if (!std::filesystem::is_directory(dir) || ::access(dir.c_str(), W_OK | X_OK) != 0)
        throw std::runtime_error("the preview directory '" + dir + "' is not a writable directory; give another --previews");
}

void write_map_previews(const std::string& maps_exr, const std::string& dir) {
    prepare_previews_dir(dir);
    std::vector<std::string> written;
    try {
        write_map_previews_into(maps_exr, dir, written);
    } catch (...) {
        for (const std::string& f : written) std::remove(f.c_str());  // a failed run leaves no previews
        throw;
    }
}

void write_map_previews_into(const std::string& maps_exr, const std::string& dir, std::vector<std::string>& written) {
    LayeredExrReader in(maps_exr);
    const int w = in.width(), h = in.height();
    // Downscale big maps so a preview stays a preview (<= 1024 px on the long side).
    const int step = std::max(1, (std::max(w, h) + 1023) / 1024);
    const int pw = (w + step - 1) / step, ph = (h + step - 1) / step;
    const int scale = std::max(1, ph / 256);
    const int bar_w = 16 * scale, label_w = 9 * 6 * scale, margin = 4 * scale;
    const int out_w = pw + margin + bar_w + margin + label_w, out_h = std::max(ph, 7 * scale * 4);
    std::vector<float> row(static_cast<size_t>(w));
    for (const std::string& name : in.channel_names()) {
        if (name.rfind("albedo.", 0) == 0 || name == "R" || name == "G" || name == "B") continue;  // colour, not a map
        std::vector<float> v(size_t(pw) * size_t(ph));
        for (int y = 0; y < ph; ++y) {
            in.read_rows(y * step, 1, {name}, {row.data()});
            for (int x = 0; x < pw; ++x) v[size_t(y) * size_t(pw) + size_t(x)] = row[size_t(x) * size_t(step)];
        }
        std::vector<float> finite;
        for (float f : v)
            if (std::isfinite(f)) finite.push_back(f);
        double lo = 0, hi = 1;
        if (!finite.empty()) {
            std::sort(finite.begin(), finite.end());
            lo = finite[size_t(0.01 * double(finite.size() - 1))];
            hi = finite[size_t(0.99 * double(finite.size() - 1))];
        }
        if (!(hi > lo)) hi = lo + (lo == 0 ? 1 : std::fabs(lo) * 0.01);
        std::vector<uint8_t> img(size_t(out_w) * size_t(out_h) * 3, 0);
        auto put = [&](int x, int y, const std::array<float, 3>& c) {
            for (int k = 0; k < 3; ++k) img[(size_t(y) * size_t(out_w) + size_t(x)) * 3 + size_t(k)] = encode_srgb(c[size_t(k)]);
        };
        for (int y = 0; y < ph; ++y)
            for (int x = 0; x < pw; ++x) {
                const float f = v[size_t(y) * size_t(pw) + size_t(x)];
                put(x, y, std::isfinite(f) ? ramp(float((f - lo) / (hi - lo))) : std::array<float, 3>{1, 0, 1});
            }
        const int bx = pw + margin;
        for (int y = 0; y < out_h; ++y)
            for (int x = bx; x < bx + bar_w; ++x) put(x, y, ramp(1.0f - float(y) / float(out_h - 1)));
        const int lx = bx + bar_w + margin;
        draw_text(img, out_w, out_h, lx, 0, label(hi), scale);
        draw_text(img, out_w, out_h, lx, out_h / 2 - 7 * scale / 2, label(0.5 * (lo + hi)), scale);
        draw_text(img, out_w, out_h, lx, out_h - 7 * scale, label(lo), scale);
        write_png_rgb8(dir + "/" + name + ".png", out_w, out_h, img,
                       name + ": colour bar from " + label(lo) + " (bottom) to " + label(hi) + " (top), 1st-99th percentile");
        written.push_back(dir + "/" + name + ".png");
    }
}

}  // namespace skinspace
