#include "image/texture_invert.h"

#include <algorithm>
#include <future>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <thread>
#include <utility>

#include "color/ocio_convert.h"
#include "core/output_policy.h"
#include "core/checksum.h"
#include "core/clock.h"
#include "core/paths.h"
#include "core/progress.h"
#include "image/color_tags.h"
#include "image/map_layers.h"
#include "image/rgb_reader.h"
#include "image/working_space.h"

namespace skinspace {

namespace {

// Residual histogram (0.001 dE00 bins to 20 dE00) for the summary's median / p99 without
// keeping a value per pixel.
struct ResidualHistogram {
    static constexpr double kBin = 0.001;
    static constexpr int kBins = 20000;
    std::vector<uint64_t> count = std::vector<uint64_t>(kBins + 1, 0);
    uint64_t total = 0;
    static size_t bin(double r) { return size_t(std::min<double>(kBins, std::max(0.0, r / kBin))); }
    double quantile(double q) const {
        if (total == 0) return 0;
        const uint64_t target = uint64_t(std::ceil(q * double(total)));
        uint64_t acc = 0;
        for (int b = 0; b <= kBins; ++b) {
            acc += count[size_t(b)];
            if (acc >= std::max<uint64_t>(1, target)) return (b + 0.5) * kBin;
        }
        return kBins * kBin;
    }
};

// The input's conversion to the working space, through one 256-entry table per channel for
// 8-bit files when the OCIO transform is per channel (sRGB - Texture -> linear, the common
// case): OCIO itself fills the tables (the 256 codes, as greys) and the tables are checked
// against OCIO on 4096 random 8-bit colours before use, so a transform that mixes channels (a
// matrix) keeps the OCIO path. 27 Mpx: a table read per channel instead of OCIO's per-pixel
// processing (0.9 s on 2 cores).
class StripConverter {
public:
    StripConverter(const InputColorConverter& convert, int integer_bits) : m_convert(convert) {
        if (integer_bits != 8 || convert.identity()) return;
        std::vector<float> grey(3 * 256);
        for (int v = 0; v < 256; ++v)
            for (int c = 0; c < 3; ++c) grey[3 * size_t(v) + size_t(c)] = float(v) / 255.0f;
        convert.to_working(grey.data(), 256);
        for (int v = 0; v < 256; ++v)
            for (int c = 0; c < 3; ++c) m_table[size_t(c)][size_t(v)] = grey[3 * size_t(v) + size_t(c)];
        constexpr size_t kChecks = 4096;
        std::vector<float> probe(3 * kChecks), via_table(3 * kChecks);
        uint64_t x = 0x9E3779B97F4A7C15ull;  // splitmix-style fixed sequence: deterministic
        for (size_t i = 0; i < 3 * kChecks; ++i) {
            x += 0x9E3779B97F4A7C15ull;
            uint64_t z = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
            probe[i] = float((z ^ (z >> 31)) & 255u) / 255.0f;
        }
        via_table = probe;
        m_lut = true;
        apply_table(via_table.data(), kChecks);
        convert.to_working(probe.data(), kChecks);
        for (size_t i = 0; i < 3 * kChecks; ++i)
            if (!(std::abs(probe[i] - via_table[i]) <= 1e-6f + 1e-5f * std::abs(probe[i]))) {
                m_lut = false;
                break;
            }
    }
    void to_working(float* rgb, size_t n) const {
        if (m_lut) apply_table(rgb, n);
        else m_convert.to_working(rgb, n);
    }

private:
    void apply_table(float* rgb, size_t n) const {
#pragma omp parallel for schedule(static)
        for (long i = 0; i < long(3 * n); ++i) {
            // 8-bit readers give code / 255 exactly; the nearest code picks the entry.
            const float v = rgb[i] * 255.0f;
            const int code = int(std::clamp(v, 0.0f, 255.0f) + 0.5f);
            rgb[i] = m_table[size_t(i % 3)][size_t(code)];
        }
    }
    const InputColorConverter& m_convert;
    bool m_lut = false;
    std::array<std::array<float, 256>, 3> m_table{};
};

// Writes one strip at a time on its own thread (the EXR writer is used by one thread at a time:
// wait() before the next start()). A failure is rethrown by wait(); the destructor waits, so
// an exception in the caller never leaves a thread writing into freed planes.
class StripWriter {
public:
    explicit StripWriter(LayeredExrWriter& writer) : m_writer(writer) {}
    ~StripWriter() {
        if (m_thread.joinable()) m_thread.join();
    }
    void start(int rows, const std::vector<const float*>& planes) {
        m_thread = std::thread([this, rows, &planes] {
            try {
                m_writer.write_rows(rows, planes);
            } catch (...) {
                m_error = std::current_exception();
            }
        });
    }
    void wait() {
        if (m_thread.joinable()) m_thread.join();
        if (m_error) std::rethrow_exception(std::exchange(m_error, nullptr));
    }

private:
    LayeredExrWriter& m_writer;
    std::thread m_thread;
    std::exception_ptr m_error;
};

// The mask, refused when it selects no pixel: a run that inverts nothing is a mistake (an
// inverted or empty mask), not a result.
std::vector<float> read_skin_mask(const std::string& path, int width, int height) {
    std::vector<float> mask = read_mask_image(path, width, height);
    if (std::none_of(mask.begin(), mask.end(), [](float w) { return w > 0.5f; }))
        throw std::runtime_error("mask '" + path + "' selects no pixel (every weight is <= 0.5): nothing to invert; "
                                 "the mask must be white (> 0.5) on the skin");
    return mask;
}

}  // namespace

TextureInvertSummary invert_texture(const Inverter& inverter, const std::string& input, const std::string& output,
                                    const TextureInvertOptions& options, const PreparedTexture* prepared) {
    if (options.strip_rows < 1) throw std::invalid_argument("invert_texture: strip_rows must be >= 1");
    // In the library, not only the CLI: every caller (Python, batches) is kept from writing over
    // its own input (core/output_policy.h).
    refuse_output_over_inputs({output}, {input, options.mask_path});
    using clock = std::chrono::steady_clock;
    TextureInvertSummary s;
    auto reader = open_rgb_image(input, options.layer);
    const int width = reader->width(), height = reader->height();
    s.width = width;
    s.height = height;
    s.pixels = uint64_t(width) * uint64_t(height);

    // The file's own colour tags decide when the user names no space (color_tags.h).
    const InputColorConverter convert(input, options.color_space, options.ocio_config, reader->default_color_space(),
                                      &s.color_warning);
    s.source_color_space = convert.source_name();
    const StripConverter strip_convert(convert, reader->integer_bits());

    // What the exposure pass kept (the same input, mask and size), else read here.
    const bool use_prepared = prepared && prepared->input == input && prepared->mask_path == options.mask_path &&
                              prepared->width == width && prepared->height == height;
    std::vector<float> own_mask;
    if (!use_prepared && !options.mask_path.empty()) own_mask = read_skin_mask(options.mask_path, width, height);
    const std::vector<float>& mask = use_prepared ? prepared->mask : own_mask;
    const float* kept_rgb = use_prepared && !prepared->working.empty() ? prepared->working.data() : nullptr;

    // The albedo layers in the working space, or in --output-colorspace (e.g. ACEScg for an
    // ACES pipeline); colorSpace and chromaticities say which, and reconstruct converts back.
    std::unique_ptr<WorkingSpaceConverter> albedo_out;
    if (!options.output_color_space.empty())
        albedo_out = std::make_unique<WorkingSpaceConverter>(options.ocio_config, options.output_color_space);
    if (albedo_out && albedo_out->identity()) albedo_out.reset();
    ExrWriteOptions exr = options.exr;
    exr.color_space = albedo_out ? albedo_out->source_name() : std::string(kWorkingColorSpace);
    if (const auto c = chromaticities_of_space(exr.color_space); c && albedo_out)
        exr.chromaticities.assign(c->begin(), c->end());
    exr.attributes[kAttrSource] = input;
    exr.attributes[kAttrSourceSpace] = s.source_color_space;
    exr.attributes[kAttrTable] = options.table_path;
    exr.attributes[kAttrTableId] = hex64(table_identity(inverter.forward().table()));
    exr.attributes[kAttrMethod] = inverse_method_name(inverter.method());
    exr.attributes[kAttrVersion] = version_string();
    exr.attributes[kAttrCreated] = utc_now_iso8601();
    if (!(options.exposure > 0) || !std::isfinite(options.exposure))
        throw std::invalid_argument("invert_texture: exposure must be a finite gain > 0");
    exr.float_attributes[kAttrExposure] = float(options.exposure);
    s.exposure = options.exposure;
    std::vector<ExrChannelSpec> channels;
    // The albedo as HALF when that loses nothing of the input: HALF input kept as is, or 8-bit
    // input. One 8-bit sRGB code step is >= 0.89 % of the linear value (at code 255; more below),
    // HALF rounds by <= 0.049 %: 18x finer than the input's own quantisation, at half the bytes
    // to compress and write (27 Mpx: 12 bytes a pixel of 54).
    const bool albedo_half = (reader->half_exact() && convert.identity() && !albedo_out) || reader->integer_bits() == 8;
    for (const char* n : kAlbedoLayers) channels.push_back({n, albedo_half});
    for (const char* n : kParamLayers) channels.push_back({n, options.half_params});
    channels.push_back({kOcclusionLayer, options.half_params});
    channels.push_back({kResidualLayer, true});
    channels.push_back({kInGamutLayer, true});
    // fit.mask only with a mask (without one every pixel is inverted: a constant layer).
    if (!mask.empty()) channels.push_back({kMaskLayer, true});
    for (const char* n : kUncertaintyLayers) channels.push_back({n, true});
    // The albedo again as the default R, G, B layer, last, so that any EXR reader (OpenCV, a
    // viewer) shows the face; it is written from the albedo planes, not copied.
    for (const char* n : kDefaultRgbLayers) channels.push_back({n, channels[0].half});
    const ExrWindow window = reader->data_window();  // a shifted or cropped EXR keeps its place
    exr.display_window = reader->display_window();
    LayeredExrWriter writer(output, window, channels, exr);  // fails early on an unwritable path

    const size_t u0 = mask.empty() ? 11 : 12;  // first uncertainty plane
    const int strip = std::min(options.strip_rows, height);
    const size_t strip_px = size_t(strip) * size_t(width);
    std::vector<float> rgb(3 * strip_px), todo_rgb(3 * strip_px), albedo_rgb(albedo_out ? 3 * strip_px : 0);
    std::vector<uint32_t> todo_idx(strip_px);
    std::vector<InverseResult> results(strip_px);
    const size_t n_planes = channels.size() - kDefaultRgbLayers.size();
    // Two sets of planes: strip k is compressed and written by a writer thread while strip k+1
    // is read, converted and inverted into the other set. The stages have serial parts (the JPEG
    // decoder, the colour dedup, the file writes) that the other stage's threads fill.
    std::vector<std::vector<float>> planes_buf[2];
    std::vector<const float*> plane_ptr_buf[2];
    for (int b = 0; b < 2; ++b) {
        planes_buf[b].assign(n_planes, std::vector<float>(strip_px));
        plane_ptr_buf[b].resize(channels.size());
        for (size_t c = 0; c < n_planes; ++c) plane_ptr_buf[b][c] = planes_buf[b][c].data();
        for (size_t c = 0; c < kDefaultRgbLayers.size(); ++c) plane_ptr_buf[b][n_planes + c] = planes_buf[b][c].data();
    }
    StripWriter strip_writer(writer);
    ResidualHistogram hist;
    Progress progress("invert " + input, height, "rows", options.progress, 5.0);

    for (int row0 = 0, k = 0; row0 < height; row0 += strip, ++k) {
        const int rows = std::min(strip, height - row0);
        const size_t n = size_t(rows) * size_t(width);
        std::vector<std::vector<float>>& planes = planes_buf[k & 1];
        auto t0 = clock::now();
        if (kept_rgb) std::copy(kept_rgb + 3 * size_t(row0) * size_t(width), kept_rgb + 3 * (size_t(row0) * size_t(width) + n), rgb.begin());
        else reader->read_rows(row0, rows, rgb.data());
        auto t1 = clock::now();
        if (!kept_rgb) strip_convert.to_working(rgb.data(), n);
        auto t2 = clock::now();
        // Pixels to invert: all of them without a mask (no copy), else the masked-in ones.
        size_t m = n;
        float* todo = rgb.data();
        if (!mask.empty()) {
            m = 0;
            for (size_t i = 0; i < n; ++i) {
                if (!(mask[size_t(row0) * size_t(width) + i] > 0.5f)) continue;
                todo_idx[m] = uint32_t(i);
                std::copy(&rgb[3 * i], &rgb[3 * i] + 3, &todo_rgb[3 * m]);
                ++m;
            }
            todo = todo_rgb.data();
        }
        if (options.ceiling) add_to_exposure_histogram(*options.ceiling, todo, m, s.exposure_hist);
        apply_exposure(rgb.data(), n, options.exposure);
        if (todo != rgb.data()) apply_exposure(todo, m, options.exposure);
        inverter.invert(todo, m, results.data(), &s.cache);
        auto t3 = clock::now();
        const float* albedo = rgb.data();
        if (albedo_out) {
            std::copy(rgb.begin(), rgb.begin() + long(3 * n), albedo_rgb.begin());
            albedo_out->from_working(albedo_rgb.data(), n);
            albedo = albedo_rgb.data();
        }
        // Planes: albedo 0-2, params 3-7, occlusion 8, residual 9, in_gamut 10, then with a
        // mask fit.mask 11; the uncertainties follow (the channel order above).
        uint64_t in_gamut = 0, non_finite = 0, non_positive = 0;
#pragma omp parallel for schedule(static)
        for (long ii = 0; ii < long(n); ++ii) {
            const size_t i = size_t(ii);
            for (size_t c = 0; c < 3; ++c) planes[c][i] = albedo[3 * i + c];
            // Outside the mask the maps are 0 (the inverted pixels are written below).
            if (!mask.empty() && !(mask[size_t(row0) * size_t(width) + i] > 0.5f))
                for (size_t c = 3; c < n_planes; ++c) planes[c][i] = 0.0f;
        }
#pragma omp parallel for schedule(static) reduction(+ : in_gamut, non_finite, non_positive)
        for (long jj = 0; jj < long(m); ++jj) {
            const size_t j = size_t(jj), i = mask.empty() ? j : todo_idx[j];
            const InverseResult& r = results[j];
            const float* px = &rgb[3 * i];
            const auto p = params_to_array(r.params);
            for (int d = 0; d < kParamCount; ++d) planes[3 + size_t(d)][i] = float(p[size_t(d)]);
            planes[8][i] = float(r.occlusion);
            planes[9][i] = float(r.residual_de00);
            planes[10][i] = r.in_gamut ? 1.0f : 0.0f;
            if (!mask.empty()) planes[11][i] = 1.0f;
            for (int d = 0; d < kParamCount; ++d) planes[u0 + size_t(d)][i] = float(r.uncertainty[size_t(d)]);
            planes[u0 + kParamCount][i] = float(r.occlusion_uncertainty);
            const bool finite = std::isfinite(px[0]) && std::isfinite(px[1]) && std::isfinite(px[2]);
            non_finite += finite ? 0 : 1;
            non_positive += finite && !(px[0] > 0 && px[1] > 0 && px[2] > 0) ? 1 : 0;
            in_gamut += r.in_gamut ? 1 : 0;
        }
        // Residual histogram: per-thread counts, summed (the counts do not depend on the split).
        uint64_t* counts = hist.count.data();
        uint64_t added = 0;
#pragma omp parallel for schedule(static) reduction(+ : counts[:ResidualHistogram::kBins + 1], added)
        for (long jj = 0; jj < long(m); ++jj) {
            const size_t j = size_t(jj), i = mask.empty() ? j : todo_idx[j];
            const float* px = &rgb[3 * i];
            if (!(std::isfinite(px[0]) && std::isfinite(px[1]) && std::isfinite(px[2]))) continue;
            ++counts[ResidualHistogram::bin(results[j].residual_de00)];
            ++added;
        }
        hist.total += added;
        s.in_gamut += in_gamut;
        s.non_finite += non_finite;
        s.non_positive += non_positive;
        s.inverted += m;
        strip_writer.wait();  // strip k - 1 written (its planes are the other set)
        strip_writer.start(rows, plane_ptr_buf[k & 1]);
        auto t4 = clock::now();
        s.seconds_read += std::chrono::duration<double>(t1 - t0).count();
        s.seconds_convert += std::chrono::duration<double>(t2 - t1).count();
        s.seconds_invert += std::chrono::duration<double>(t3 - t2).count();
        s.seconds_write += std::chrono::duration<double>(t4 - t3).count();
        progress.advance(rows);
    }
    auto t0 = clock::now();
    strip_writer.wait();
    writer.commit();
    s.seconds_write += seconds_since(t0);
    progress.finish();
    s.residual_median_de00 = hist.quantile(0.5);
    s.residual_p99_de00 = hist.quantile(0.99);
    return s;
}

ExposureHistogram texture_exposure_histogram(const GamutCeiling& ceiling, const std::string& input,
                                             const TextureInvertOptions& options, PreparedTexture* keep) {
    if (options.strip_rows < 1) throw std::invalid_argument("texture_exposure_histogram: strip_rows must be >= 1");
    auto reader = open_rgb_image(input, options.layer);
    const int width = reader->width(), height = reader->height();
    const InputColorConverter convert(input, options.color_space, options.ocio_config, reader->default_color_space(),
                                      nullptr);
    const StripConverter strip_convert(convert, reader->integer_bits());
    // The mask is decoded on its own thread while the image is (two serial decoders: 27 Mpx
    // JPEGs, 0.6 s each).
    std::future<std::vector<float>> mask_read;
    if (!options.mask_path.empty())
        mask_read = std::async(std::launch::async, read_skin_mask, options.mask_path, width, height);
    // Larger strips than the inverse's: nothing but the colours is kept per pixel.
    const int strip = std::min(std::max(options.strip_rows, 256), height);
    const uint64_t working_bytes = 3 * sizeof(float) * uint64_t(width) * uint64_t(height);
    const size_t pixels = size_t(width) * size_t(height);
    ExposureHistogram hist;
    std::vector<float> mask;
    // Kept: the whole image is read and converted while the mask decodes, then counted at once;
    // else strip by strip, the mask first.
    const bool keep_all = keep && working_bytes <= kKeepWorkingBytes;
    std::vector<float> working(keep_all ? 3 * pixels : 0), rgb(keep_all ? 0 : 3 * size_t(strip) * size_t(width));
    if (!keep_all && mask_read.valid()) mask = mask_read.get();
    for (int row0 = 0; row0 < height; row0 += strip) {
        const int rows = std::min(strip, height - row0);
        const size_t n = size_t(rows) * size_t(width), first = size_t(row0) * size_t(width);
        float* px = keep_all ? working.data() + 3 * first : rgb.data();
        reader->read_rows(row0, rows, px);
        strip_convert.to_working(px, n);
        if (!keep_all) add_to_exposure_histogram(ceiling, px, n, hist, mask.empty() ? nullptr : mask.data() + first);
    }
    if (keep_all) {
        if (mask_read.valid()) mask = mask_read.get();
        add_to_exposure_histogram(ceiling, working.data(), pixels, hist, mask.empty() ? nullptr : mask.data());
    }
    if (keep) {
        keep->input = input;
        keep->mask_path = options.mask_path;
        keep->width = width;
        keep->height = height;
        keep->mask = std::move(mask);
        keep->working = std::move(working);
    }
    return hist;
}

}  // namespace skinspace
