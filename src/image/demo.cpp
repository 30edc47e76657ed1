#include "image/demo.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>


#include "core/atomic_file.h"
#include "image/demo_face.h"
#include "image/map_layers.h"
#include "image/previews.h"
#include "image/working_space.h"

namespace skinspace {

void render_albedo(const ForwardMap& forward, const std::array<const float*, kParamCount>& params,
                   const float* occlusion, size_t n, float* rgb) {
    const size_t kBlock = 1 << 16;
    std::vector<SkinParams> p(std::min(n, kBlock));
    std::vector<ForwardColor> c(p.size());
    for (size_t s = 0; s < n; s += kBlock) {
        const size_t m = std::min(kBlock, n - s);
        for (size_t i = 0; i < m; ++i)
            p[i] = SkinParams{params[0][s + i], params[1][s + i], params[2][s + i], params[3][s + i], params[4][s + i]};
        forward.colors(p.data(), m, c.data());
        for (size_t i = 0; i < m; ++i)
            for (int k = 0; k < 3; ++k) rgb[3 * (s + i) + size_t(k)] = occlusion[s + i] * float(c[i].rgb_linear[k]);
    }
}

namespace {

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return 0;
    const size_t k = std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5));
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return v[k];
}

void write_srgb_png(const std::string& path, const std::vector<float>& rgb_linear, int width, int height) {
    std::vector<float> px = rgb_linear;
    WorkingSpaceConverter("", "sRGB - Texture").from_working(px.data(), px.size() / 3);
    std::vector<uint8_t> bytes(px.size());
    for (size_t i = 0; i < px.size(); ++i) bytes[i] = uint8_t(std::lround(std::clamp(px[i], 0.0f, 1.0f) * 255.0f));
    write_png_rgb8(path, width, height, bytes);
}

}  // namespace

FaceSkin face_skin_for_inverse(const SkinTable& table, const InverseOptions& options) {
    // Compared by value, so resolved options (InverseMap::options()) work as well as raw ones.
    const InverseOptions prior = resolve_prior(table, options);
    if (prior.prior.typical_min == FitPrior{}.typical_min && prior.prior.typical_max == FitPrior{}.typical_max)
        return FaceSkin{};
    return face_skin_for_box(prior.prior.typical_min, prior.prior.typical_max, prior.prior.occlusion_center);
}

DemoReport run_demo(const Inverter& inverter, const DemoOptions& options) {
    std::error_code ec;
    std::filesystem::create_directories(options.out_dir, ec);
    if (ec) throw std::runtime_error("cannot create the demo directory '" + options.out_dir + "': " + ec.message());
    const ForwardMap& forward = inverter.forward();
    // The face is drawn from the inverse's own prior: MODEL.md's typical box, or the table's skin
    // prior (where measured skin lies in its model), so the demo measures the inverse on skin
    // as the table describes it.
    const FaceSkin skin = face_skin_for_inverse(forward.table(), inverter.setup().inverse);
    const FaceMaps face = synthesize_face(options.width, options.height, options.seed, skin);
    const size_t n = size_t(face.width) * size_t(face.height);
    std::array<const float*, kParamCount> p{};
    for (int d = 0; d < kParamCount; ++d) p[size_t(d)] = face.params[size_t(d)].data();
    std::vector<float> rgb(3 * n);
    render_albedo(forward, p, face.occlusion.data(), n, rgb.data());

    DemoReport rep;
    rep.prior = describe_prior(forward.table(), inverter.setup().inverse.prior_source);
    rep.albedo_path = options.out_dir + "/albedo.exr";
    rep.truth_path = options.out_dir + "/truth_maps.exr";
    rep.maps_path = options.out_dir + "/maps.exr";
    const ExrWindow window{0, 0, face.width - 1, face.height - 1};
    std::vector<float> planes(3 * n);
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) planes[size_t(c) * n + i] = rgb[3 * i + size_t(c)];
    {
        ExrWriteOptions o;
        o.attributes["skinspace:demo"] = "synthetic face, seed " + std::to_string(options.seed);
        LayeredExrWriter w(rep.albedo_path, window, {{"R", true}, {"G", true}, {"B", true}}, o);
        w.write_rows(face.height, {planes.data(), planes.data() + n, planes.data() + 2 * n});
        w.commit();
    }
    {
        std::vector<ExrChannelSpec> ch;
        std::vector<const float*> data;
        for (int c = 0; c < 3; ++c) {
            ch.push_back({kAlbedoLayers[size_t(c)]});
            data.push_back(planes.data() + size_t(c) * n);
        }
        for (int d = 0; d < kParamCount; ++d) {
            ch.push_back({kParamLayers[size_t(d)]});
            data.push_back(p[size_t(d)]);
        }
        ch.push_back({kOcclusionLayer});
        data.push_back(face.occlusion.data());
        ExrWriteOptions o;
        o.attributes["skinspace:demo"] = "truth maps, seed " + std::to_string(options.seed);
        LayeredExrWriter w(rep.truth_path, window, ch, o);
        w.write_rows(face.height, data);
        w.commit();
    }
    write_srgb_png(options.out_dir + "/albedo.png", rgb, face.width, face.height);

    TextureInvertOptions t;
    t.table_path = options.table_path;
    t.progress = options.progress;
    rep.invert = invert_texture(inverter, rep.albedo_path, rep.maps_path, t);
    rep.closure_median_de00 = rep.invert.residual_median_de00;
    rep.closure_p99_de00 = rep.invert.residual_p99_de00;

    LayeredExrReader maps(rep.maps_path);
    std::vector<float> got(n);
    for (int d = 0; d <= kParamCount; ++d) {
        maps.read_rows(0, face.height, {d < kParamCount ? kParamLayers[size_t(d)] : kOcclusionLayer}, {got.data()});
        const float* truth = d < kParamCount ? p[size_t(d)] : face.occlusion.data();
        std::vector<double> abs_err(n), rel_err(n);
        for (size_t i = 0; i < n; ++i) {
            abs_err[i] = std::fabs(double(got[i]) - double(truth[i]));
            rel_err[i] = abs_err[i] / std::max(1e-9, std::fabs(double(truth[i])));
        }
        rep.errors.push_back({d < kParamCount ? kParamNames[size_t(d)] : kOcclusionName, quantile(abs_err, 0.5), quantile(abs_err, 0.9), quantile(rel_err, 0.5)});
    }
    if (options.previews) write_map_previews(rep.maps_path, options.out_dir + "/previews");
    return rep;
}

std::string format_demo_report(const DemoReport& r) {
    char buf[256];
    std::string s;
    std::snprintf(buf, sizeof buf, "demo: %d x %d synthetic face; inverted %llu pixels, %llu in gamut\n", r.invert.width,
                  r.invert.height, (unsigned long long)r.invert.inverted, (unsigned long long)r.invert.in_gamut);
    s += buf;
    if (!r.prior.empty()) s += "face drawn from, and inverted with, " + r.prior + "\n";
    std::snprintf(buf, sizeof buf, "closure dE00 (forward(inverse(rgb)) vs rgb): median %.4f  p99 %.4f\n",
                  r.closure_median_de00, r.closure_p99_de00);
    s += buf;
    s += "map               median |err|     p90 |err|   median rel err\n";
    for (const MapError& e : r.errors) {
        std::snprintf(buf, sizeof buf, "%-16s %12.5g  %12.5g  %12.2f%%\n", e.name.c_str(), e.median_abs, e.p90_abs,
                      100 * e.median_rel);
        s += buf;
    }
    s += "files: " + r.albedo_path + " (input), " + r.truth_path + " (truth), " + r.maps_path + " (recovered)\n";
    return s;
}

}  // namespace skinspace
