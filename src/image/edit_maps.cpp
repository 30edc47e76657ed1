#include "image/edit_maps.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/output_policy.h"
#include "core/clock.h"
#include "core/format.h"
#include "image/map_layers.h"
#include "image/rgb_reader.h"

namespace skinspace {

namespace {

// The editable maps: the five parameters, then occlusion.
const std::array<const char*, kParamCount + 1> kMapNames = {kParamNames[0], kParamNames[1], kParamNames[2],
                                                            kParamNames[3], kParamNames[4], kOcclusionName};

std::string map_list() {
    std::string s;
    for (const char* n : kMapNames) s += (s.empty() ? "" : ", ") + std::string(n);
    return s;
}

// One box pass of half-width r along rows (stride 1) or columns (stride width), edge-clamped.
void box_pass(std::vector<float>& v, int width, int height, int r, bool along_x) {
    const int len = along_x ? width : height, lines = along_x ? height : width;
    const size_t step = along_x ? 1 : size_t(width);
#pragma omp parallel
    {
        std::vector<double> line(static_cast<size_t>(len));
#pragma omp for schedule(static)
        for (int l = 0; l < lines; ++l) {
            const size_t base = along_x ? size_t(l) * size_t(width) : size_t(l);
            for (int i = 0; i < len; ++i) line[size_t(i)] = v[base + size_t(i) * step];
            double sum = 0;
            for (int k = -r; k <= r; ++k) sum += line[size_t(std::clamp(k, 0, len - 1))];
            for (int i = 0; i < len; ++i) {
                v[base + size_t(i) * step] = float(sum / double(2 * r + 1));
                sum += line[size_t(std::clamp(i + r + 1, 0, len - 1))] - line[size_t(std::clamp(i - r, 0, len - 1))];
            }
        }
    }
}

}  // namespace

std::vector<std::string> preset_names() { return {"tan", "blush", "pallor", "deocclude"}; }

std::vector<ParamEdit> preset_edits(const std::string& preset) {
    if (preset == "tan") return {{0, 'x', 1.8}, {1, '+', 0.02}};
    if (preset == "blush") return {{2, 'x', 1.7}, {3, '+', 0.05}};
    if (preset == "pallor") return {{2, 'x', 0.5}, {3, '+', -0.05}};
    if (preset == "deocclude") return {{5, '=', 1.0}};
    std::string list;
    for (const auto& p : preset_names()) list += (list.empty() ? "" : ", ") + p;
    throw std::invalid_argument("--preset '" + preset + "' is not one of: " + list);
}

ParamEdit parse_param_edit(const std::string& map_name, const std::string& text) {
    ParamEdit e;
    e.map = -1;
    for (int i = 0; i <= kParamCount; ++i)
        if (map_name == kMapNames[i]) e.map = i;
    if (e.map < 0) throw std::invalid_argument("no map '" + map_name + "' to edit (maps: " + map_list() + ")");
    const std::string form = " (use x1.3 to multiply, +0.02 or -0.02 to add, =0.6 to set)";
    std::string flag = "--" + map_name;  // as the user typed it: --thickness-um edits thickness_um
    std::replace(flag.begin(), flag.end(), '_', '-');
    if (text.size() < 2) throw std::invalid_argument(flag + " '" + text + "' is not an edit" + form);
    std::string number = text.substr(1);
    switch (text[0]) {
        case 'x':
        case '*': e.op = 'x'; break;
        case '+': e.op = '+'; break;
        case '-': e.op = '+'; number = text; break;
        case '=': e.op = '='; break;
        default: throw std::invalid_argument(flag + " '" + text + "' is not an edit" + form);
    }
    try {
        size_t used = 0;
        e.value = std::stod(number, &used);
        if (used != number.size() || !std::isfinite(e.value)) throw std::invalid_argument(number);
    } catch (const std::exception&) {
        throw std::invalid_argument(flag + " '" + text + "': '" + number + "' is not a number" + form);
    }
    if (e.op == 'x' && e.value < 0)
        throw std::invalid_argument(flag + " '" + text + "': a factor must be >= 0");
    return e;
}

void feather_mask(std::vector<float>& mask, int width, int height, double feather_px) {
    if (!(feather_px > 0)) return;
    // Three box passes of width w have variance 3 (w^2 - 1) / 12; sigma = feather / 2.
    const double sigma = feather_px / 2;
    const int r = std::max(1, int(std::lround((std::sqrt(4 * sigma * sigma + 1) - 1) / 2)));
    for (int pass = 0; pass < 3; ++pass) {
        box_pass(mask, width, height, r, true);
        box_pass(mask, width, height, r, false);
    }
}

MapsValidity edit_maps(const ForwardMap& forward, const std::string& maps_path, const std::string& output,
               const EditOptions& options) {
    refuse_output_over_inputs({output}, {maps_path, options.mask_path});  // any caller, not only the CLI
    if (!(options.feather_px >= 0 && options.feather_px <= 10000))
        throw std::invalid_argument("--feather " + format_number(options.feather_px) + " is outside 0..10000 pixels");
    if (options.feather_px > 0 && options.mask_path.empty())
        throw std::invalid_argument("--feather needs --mask (it softens the mask's edges)");
    LayeredExrReader in(maps_path);
    require_maps_layers(in);
    const int width = in.width(), height = in.height();
    for (const ParamEdit& e : options.edits)
        if (e.map == kParamCount && !in.has_channel(kOcclusionLayer))
            throw std::runtime_error("'" + maps_path + "' has no " + kOcclusionLayer + " layer to edit");
    std::vector<float> mask;
    if (!options.mask_path.empty()) {
        mask = read_mask_image(options.mask_path, width, height);
        feather_mask(mask, width, height, options.feather_px);
    }

    const std::vector<std::string>& names = in.channel_names();
    std::vector<ExrChannelSpec> channels;
    for (const auto& n : names) channels.push_back({n, in.channel_is_half(n)});
    auto index_of = [&](const std::string& n) {
        return int(std::find(names.begin(), names.end(), n) - names.begin());
    };
    int map_channel[kParamCount + 1];
    for (int d = 0; d < kParamCount; ++d) map_channel[d] = index_of(kParamLayers[size_t(d)]);
    map_channel[kParamCount] = in.has_channel(kOcclusionLayer) ? index_of(kOcclusionLayer) : -1;
    const int mask_channel = in.has_channel(kMaskLayer) ? index_of(kMaskLayer) : -1;
    double lo[kParamCount + 1], hi[kParamCount + 1];
    for (int d = 0; d < kParamCount; ++d) {
        lo[d] = forward.table().grid.axes[size_t(d)].min;
        hi[d] = forward.table().grid.axes[size_t(d)].max;
    }
    lo[kParamCount] = 1e-3;
    hi[kParamCount] = 1;

    ExrWriteOptions exr = options.exr;
    const auto attrs = in.string_attributes();
    exr.color_space = in.attribute("colorSpace").empty() ? exr.color_space : in.attribute("colorSpace");
    exr.display_window = in.display_window();
    for (const auto& [k, v] : attrs)
        if (k != "colorSpace") exr.attributes[k] = v;
    std::string history = in.attribute(kAttrEdits);
    std::string line = utc_now_iso8601() + " ";
    for (const ParamEdit& e : options.edits)
        line += std::string(kMapNames[e.map]) + " " + (e.op == 'x' ? "x" : e.op == '=' ? "=" : e.value >= 0 ? "+" : "") +
                format_number(e.value) + "; ";
    if (!options.mask_path.empty()) line += "mask " + options.mask_path + " feather " + format_number(options.feather_px) + "px; ";
    if (!options.description.empty()) line += options.description;
    exr.attributes[kAttrEdits] = history.empty() ? line : history + "\n" + line;
    LayeredExrWriter writer(output, in.data_window(), channels, exr);

    const int strip = std::min(options.strip_rows, height);
    const size_t strip_px = size_t(strip) * size_t(width);
    std::vector<std::vector<float>> planes(names.size(), std::vector<float>(strip_px));
    std::vector<float*> ptr;
    std::vector<const float*> cptr;
    for (auto& p : planes) {
        ptr.push_back(p.data());
        cptr.push_back(p.data());
    }
    const MapPixelCheck check(forward.table());
    MapsValidity validity;
    std::vector<uint8_t> bad(strip_px);
    for (int row0 = 0; row0 < height; row0 += strip) {
        const int rows = std::min(strip, height - row0);
        const size_t n = size_t(rows) * size_t(width);
        in.read_rows(row0, rows, names, ptr);
        for (size_t i = 0; i < n; ++i) {
            bad[i] = 0;
            if (mask_channel >= 0 && !(planes[size_t(mask_channel)][i] > 0.5f)) continue;
            float p[kParamCount];
            for (int d = 0; d < kParamCount; ++d) p[d] = planes[size_t(map_channel[d])][i];
            const bool params_ok = check.params_valid(p);
            const bool occ_ok =
                map_channel[kParamCount] < 0 || MapPixelCheck::occlusion_valid(planes[size_t(map_channel[kParamCount])][i]);
            ++validity.pixels;
            validity.bad_params += !params_ok;
            validity.bad_occlusion += params_ok && !occ_ok;
            bad[i] = !(params_ok && occ_ok);
        }
        for (const ParamEdit& e : options.edits) {
            float* v = planes[size_t(map_channel[e.map])].data();
            for (size_t i = 0; i < n; ++i) {
                if (bad[i]) continue;  // never turn a NaN or forged value into a valid-looking one
                if (mask_channel >= 0 && !(planes[size_t(mask_channel)][i] > 0.5f)) continue;
                const float w = mask.empty() ? 1.0f : mask[size_t(row0) * size_t(width) + i];
                if (w <= 0) continue;
                const double old = v[i];
                double now = e.op == 'x' ? old * e.value : e.op == '+' ? old + e.value : e.value;
                now = std::clamp(now, lo[e.map], hi[e.map]);
                if (now == old) continue;  // identity edits and saturated values stay bit-identical
                v[i] = w >= 1 ? float(now) : float(old + double(w) * (now - old));
            }
        }
        writer.write_rows(rows, cptr);
    }
    writer.commit();
    return validity;
}

}  // namespace skinspace
