#include "image/reconstruct.h"

#include <algorithm>
#include <memory>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>

#include "color/color_matcher.h"
#include "color/illuminant.h"
#include "color/srgb.h"
#include "core/output_policy.h"
#include "core/clock.h"
#include "core/format.h"
#include "core/progress.h"
#include "image/color_tags.h"
#include "image/map_layers.h"
#include "image/working_space.h"

namespace skinspace {

std::vector<double> parse_band_list(const std::string& text) {
    std::vector<double> out;
    auto number = [&](const std::string& s) {
        try {
            size_t used = 0;
            const double v = std::stod(s, &used);
            if (used != s.size() || !std::isfinite(v)) throw std::invalid_argument(s);
            return v;
        } catch (const std::exception&) {
            throw std::invalid_argument("--bands '" + text + "': '" + s +
                                        "' is not a number (use e.g. 850,940 or 700:1000:50, in nm)");
        }
    };
    if (text.find(':') != std::string::npos) {
        std::stringstream ss(text);
        std::string a, b, c;
        std::getline(ss, a, ':');
        std::getline(ss, b, ':');
        std::getline(ss, c, ':');
        const double start = number(a), stop = number(b), step = number(c);
        if (!(step > 0) || stop < start)
            throw std::invalid_argument("--bands '" + text + "': need start <= stop and step > 0 (e.g. 700:1000:50)");
        for (int i = 0;; ++i) {
            const double v = start + i * step;
            if (v > stop + 1e-9 || i > 100000) break;
            out.push_back(v);
        }
    } else {
        std::stringstream ss(text);
        std::string item;
        while (std::getline(ss, item, ','))
            if (!item.empty()) out.push_back(number(item));
    }
    if (out.empty()) throw std::invalid_argument("--bands '" + text + "' names no wavelength");
    return out;
}

namespace {

std::string band_name(double nm) {
    std::ostringstream s;
    s << "band_" << format_number(nm) << "nm.Y";  // two parts: layer band_850nm, channel Y
    return s.str();
}

}  // namespace

MapsValidity reconstruct_albedo(const ForwardMap& forward, const std::string& maps_path, const std::string& output,
                        const ReconstructOptions& options) {
    refuse_output_over_inputs({output}, {maps_path});  // any caller, not only the CLI
    const std::vector<double>& wl = forward.table().wavelengths_nm;
    for (double b : options.bands_nm)
        if (!(b >= wl.front() && b <= wl.back()))
            throw std::invalid_argument("band " + format_number(b) + " nm is outside the table's wavelengths " +
                                        format_number(wl.front()) + "-" + format_number(wl.back()) + " nm");
    std::vector<ColorMatcher> lights;
    for (const std::string& name : options.illuminants) lights.emplace_back(wl, load_illuminant(name), load_observer("2"));
    LayeredExrReader in(maps_path);
    require_maps_layers(in);
    const bool has_occlusion = in.has_channel(kOcclusionLayer), has_mask = in.has_channel(kMaskLayer);
    const bool has_albedo = in.has_channel(kAlbedoLayers[0]) && in.has_channel(kAlbedoLayers[1]) &&
                            in.has_channel(kAlbedoLayers[2]);
    WorkingSpaceConverter convert(options.ocio_config, options.color_space.empty() ? kWorkingColorSpace : options.color_space);
    // Albedo layers written in another space (invert --output-colorspace) come back to working.
    std::unique_ptr<WorkingSpaceConverter> albedo_in;
    if (const std::string cs = in.attribute("colorSpace"); has_albedo && !cs.empty() && cs != kWorkingColorSpace) {
        albedo_in = std::make_unique<WorkingSpaceConverter>(options.ocio_config, cs);
        if (albedo_in->identity()) albedo_in.reset();
    }

    std::vector<ExrChannelSpec> channels = {{"R"}, {"G"}, {"B"}};
    for (double b : options.bands_nm) channels.push_back({band_name(b)});
    for (const auto& m : lights)
        for (const char* c : {".R", ".G", ".B"}) channels.push_back({"render_" + m.illuminant_name() + c});
    const size_t i_invalid = channels.size();
    channels.push_back({"fit.invalid", true});
    ExrWriteOptions exr = options.exr;
    exr.color_space = convert.source_name();  // the output space (the converter's "source" side)
    if (const auto c = chromaticities_of_space(exr.color_space)) exr.chromaticities.assign(c->begin(), c->end());
    exr.display_window = in.display_window();
    for (const auto& [k, v] : in.string_attributes())
        if (k.rfind("skinspace:", 0) == 0) exr.attributes[k] = v;
    exr.attributes["skinspace:reconstructed_from"] = maps_path;
    exr.attributes["skinspace:occlusion"] = options.keep_occlusion ? "keep" : "remove";
    exr.attributes[kAttrCreated] = utc_now_iso8601();
    LayeredExrWriter writer(output, in.data_window(), channels, exr);

    const int width = in.width(), height = in.height();
    const int strip = std::min(options.strip_rows, height);
    const size_t strip_px = size_t(strip) * size_t(width);
    std::vector<std::string> names(kParamLayers.begin(), kParamLayers.end());
    if (has_occlusion) names.push_back(kOcclusionLayer);
    if (has_mask) names.push_back(kMaskLayer);
    if (has_albedo) names.insert(names.end(), kAlbedoLayers.begin(), kAlbedoLayers.end());
    std::vector<std::vector<float>> src(names.size(), std::vector<float>(strip_px));
    std::vector<float*> src_ptr;
    for (auto& v : src) src_ptr.push_back(v.data());
    const size_t i_occ = kParamCount, i_mask = i_occ + (has_occlusion ? 1 : 0), i_alb = i_mask + (has_mask ? 1 : 0);
    std::vector<std::vector<float>> out(channels.size(), std::vector<float>(strip_px));
    std::vector<const float*> out_ptr;
    for (auto& v : out) out_ptr.push_back(v.data());
    std::vector<SkinParams> params(strip_px);
    std::vector<ForwardColor> colors(strip_px);
    std::vector<float> rgb(3 * strip_px);
    // Spectra only when bands or illuminants ask for them, in sub-batches (311 floats a pixel).
    const bool need_spectra = !options.bands_nm.empty() || !lights.empty();
    const size_t kSub = 8192;
    std::vector<float> spectra(need_spectra ? kSub * wl.size() : 0);
    std::vector<std::pair<size_t, float>> band_at;  // lower index and fraction per band
    for (double b : options.bands_nm) {
        size_t k = size_t(std::upper_bound(wl.begin(), wl.end(), b) - wl.begin());
        k = std::clamp<size_t>(k, 1, wl.size() - 1) - 1;
        band_at.push_back({k, float((b - wl[k]) / (wl[k + 1] - wl[k]))});
    }
    std::vector<Eigen::MatrixX3f> light_w;
    for (const auto& m : lights) light_w.push_back(m.weights().cast<float>());
    const Eigen::Matrix3f xyz_to_rgb = xyz_to_linear_srgb_matrix().cast<float>();
    Progress progress("reconstruct " + maps_path, height, "rows", options.progress, 5.0);
    const MapPixelCheck check(forward.table());
    MapsValidity validity;
    std::vector<uint8_t> bad(strip_px);
    const auto& ax = forward.table().grid.axes;
    const SkinParams valid_point{ax[0].min, ax[1].min, ax[2].min, ax[3].min, ax[4].min};

    for (int row0 = 0; row0 < height; row0 += strip) {
        const int rows = std::min(strip, height - row0);
        const size_t n = size_t(rows) * size_t(width);
        in.read_rows(row0, rows, names, src_ptr);
        auto masked_out = [&](size_t i) { return has_mask && !(src[i_mask][i] > 0.5f); };
        if (albedo_in && has_mask) {
            std::vector<float> px(3 * n);
            for (size_t i = 0; i < n; ++i)
                for (int c = 0; c < 3; ++c) px[3 * i + size_t(c)] = src[i_alb + size_t(c)][i];
            albedo_in->to_working(px.data(), n);
            for (size_t i = 0; i < n; ++i)
                for (int c = 0; c < 3; ++c) src[i_alb + size_t(c)][i] = px[3 * i + size_t(c)];
        }
        for (size_t i = 0; i < n; ++i) {
            const float p[kParamCount] = {src[0][i], src[1][i], src[2][i], src[3][i], src[4][i]};
            const bool params_ok = check.params_valid(p);
            const bool occ_ok = !has_occlusion || MapPixelCheck::occlusion_valid(src[i_occ][i]);
            bad[i] = !masked_out(i) && !(params_ok && occ_ok);
            if (!masked_out(i)) {
                ++validity.pixels;
                validity.bad_params += !params_ok;
                validity.bad_occlusion += params_ok && !occ_ok;
            }
            // An invalid pixel goes through the forward map at a valid point (its output is
            // overwritten with 0 below): a NaN must not reach the interpolation.
            params[i] = params_ok ? SkinParams{p[0], p[1], p[2], p[3], p[4]} : valid_point;
        }
        forward.colors(params.data(), n, colors.data());
        auto occ = [&](size_t i) {
            if (bad[i]) return 0.0f;  // rendered 0 everywhere, flagged in fit.invalid
            return options.keep_occlusion && has_occlusion ? src[i_occ][i] : 1.0f;
        };
        for (size_t i = 0; i < n; ++i) {
            if (masked_out(i) && has_albedo) {
                for (int c = 0; c < 3; ++c) rgb[3 * i + size_t(c)] = src[i_alb + size_t(c)][i];
            } else {
                for (int c = 0; c < 3; ++c) rgb[3 * i + size_t(c)] = occ(i) * float(colors[i].rgb_linear[c]);
            }
        }
        convert.from_working(rgb.data(), n);
        for (size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) out[size_t(c)][i] = rgb[3 * i + size_t(c)];
        if (need_spectra) {
            const size_t nb = options.bands_nm.size();
            for (size_t s0 = 0; s0 < n; s0 += kSub) {
                const size_t m = std::min(kSub, n - s0);
                forward.spectra(params.data() + s0, m, spectra.data());
                for (size_t b = 0; b < nb; ++b)
                    for (size_t j = 0; j < m; ++j) {
                        const float* r = &spectra[j * wl.size()];
                        const auto [k, f] = band_at[b];
                        out[3 + b][s0 + j] = masked_out(s0 + j) ? 0.0f : occ(s0 + j) * (r[k] * (1 - f) + r[k + 1] * f);
                    }
                const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> R(
                    spectra.data(), Eigen::Index(m), Eigen::Index(wl.size()));
                for (size_t l = 0; l < light_w.size(); ++l) {
                    const Eigen::MatrixX3f xyz = R * light_w[l];
                    std::vector<float> lit(3 * m);
                    for (size_t j = 0; j < m; ++j) {
                        const Eigen::Vector3f c = xyz_to_rgb * xyz.row(Eigen::Index(j)).transpose();
                        const float o = masked_out(s0 + j) ? 0.0f : occ(s0 + j);
                        for (int k = 0; k < 3; ++k) lit[3 * j + size_t(k)] = o * c[k];
                    }
                    convert.from_working(lit.data(), m);
                    for (size_t j = 0; j < m; ++j)
                        for (int k = 0; k < 3; ++k) out[3 + nb + 3 * l + size_t(k)][s0 + j] = lit[3 * j + size_t(k)];
                }
            }
        }
        for (size_t i = 0; i < n; ++i) {
            if (bad[i]) out[0][i] = out[1][i] = out[2][i] = 0.0f;
            out[i_invalid][i] = bad[i] ? 1.0f : 0.0f;
        }
        writer.write_rows(rows, out_ptr);
        progress.advance(rows);
    }
    writer.commit();
    progress.finish();
    return validity;
}

}  // namespace skinspace
