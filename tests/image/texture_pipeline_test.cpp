// invert -> reconstruct -> edit on small images and the tests' small table: the round trip,
// bit-identical identity edits, bad pixels, masks, bands and illuminant renders.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/color_matcher.h"
#include "color/srgb.h"
#include "forward/maps_fixture.h"
#include "inverse/cache_batch.h"
#include "image/demo.h"
#include "image/demo_face.h"
#include "image/edit_maps.h"
#include "image/map_layers.h"
#include "image/reconstruct.h"
#include "image/texture_invert.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;
using testing::maps_table;

struct Fixture {
    std::shared_ptr<const ForwardMap> forward = std::make_shared<const ForwardMap>(maps_table());
    std::shared_ptr<const InverseMap> inverse_ptr = std::make_shared<const InverseMap>(forward);
    const InverseMap& inverse = *inverse_ptr;
    std::shared_ptr<const RgbCache> cache_ptr = [this] {
        RgbCacheOptions o;
        o.resolution = 16;
        o.continuation_passes = 0;
        o.consistency_passes = 0;  // the pipeline's plumbing, not the lattice, is under test here
        return std::make_shared<const RgbCache>(RgbCache::build(inverse, o));
    }();
    const RgbCache& cache = *cache_ptr;
    // The inverter of a method on the fixture's table, inverse and small cache.
    std::unique_ptr<Inverter> inverter(const std::string& method = "cache") const {
        InverterSetup setup;
        setup.method = parse_inverse_method(method);
        return make_inverter(setup, InverterTables{forward, inverse_ptr, cache_ptr});
    }
};
const Fixture& fixture() {
    static Fixture f;
    return f;
}

// Writes an albedo EXR (linear, HALF as captures are) of the synthetic face at w x h; returns
// the rendered (unquantised) colours.
std::vector<float> write_face(const std::string& path, int w, int h, const ForwardMap& forward) {
    const FaceMaps face = synthesize_face(w, h, 3);
    const size_t n = size_t(w) * h;
    std::array<const float*, kParamCount> p{};
    for (int d = 0; d < kParamCount; ++d) p[size_t(d)] = face.params[size_t(d)].data();
    std::vector<float> rgb(3 * n), planes(3 * n);
    render_albedo(forward, p, face.occlusion.data(), n, rgb.data());
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) planes[size_t(c) * n + i] = rgb[3 * i + size_t(c)];
    LayeredExrWriter wr(path, {0, 0, w - 1, h - 1}, {{"R", true}, {"G", true}, {"B", true}});
    wr.write_rows(h, {planes.data(), planes.data() + n, planes.data() + 2 * n});
    wr.commit();
    return rgb;
}

std::vector<float> read_channel(const std::string& path, const std::string& name) {
    LayeredExrReader r(path);
    std::vector<float> v(size_t(r.width()) * r.height());
    r.read_rows(0, r.height(), {name}, {v.data()});
    return v;
}

double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
    return v[v.size() / 2];
}

Eigen::Vector3d lab_of(const Eigen::Vector3d& rgb) { return xyz_to_lab(linear_srgb_to_xyz(rgb), srgb_white_xyz()); }

// The issue's round-trip figure: dE00 median <= 0.1 on in-gamut pixels.
constexpr double kRoundTripMedianDe00 = 0.1;

TEST(TexturePipeline, InvertThenReconstructGivesTheInputBackByBothMethods) {
    testing::TempDir dir;
    const Fixture& f = fixture();
    const std::string in = dir.file("face.exr");
    write_face(in, 48, 40, *f.forward);
    for (const char* method : {"cache", "flann"}) {
        TextureInvertOptions o;
        o.progress = false;
        o.strip_rows = 7;  // several strips, the last one partial
        const std::string maps = dir.file(std::string("maps_") + method + ".exr");
        const TextureInvertSummary s = invert_texture(*f.inverter(method), in, maps, o);
        EXPECT_EQ(s.pixels, 48u * 40u);
        EXPECT_EQ(s.inverted, s.pixels);
        ReconstructOptions r;
        r.progress = false;
        const std::string back = dir.file(std::string("back_") + method + ".exr");
        reconstruct_albedo(*f.forward, maps, back, r);
        const auto ir = read_channel(in, "R"), ig = read_channel(in, "G"), ib = read_channel(in, "B");
        const auto br = read_channel(back, "R"), bg = read_channel(back, "G"), bb = read_channel(back, "B");
        const auto gamut = read_channel(maps, kInGamutLayer), residual = read_channel(maps, kResidualLayer);
        // The stored albedo is the input as read (HALF in, no conversion: bit-identical).
        EXPECT_EQ(read_channel(maps, kAlbedoLayers[0]), ir);
        std::vector<double> de;
        for (size_t i = 0; i < ir.size(); ++i) {
            if (gamut[i] != 1.0f) continue;
            const double d = ciede2000(lab_of({br[i], bg[i], bb[i]}), lab_of({ir[i], ig[i], ib[i]}));
            de.push_back(d);
            // The residual layer is this same difference (HALF-stored, computed before the
            // parameters were rounded to HALF: 0.02 dE00 covers both).
            EXPECT_NEAR(d, residual[i], 0.02 + 0.01 * d) << method << " pixel " << i;
        }
        ASSERT_GT(de.size(), ir.size() * 9 / 10) << method << ": most of the face must be in gamut";
        std::printf("round trip %s: dE00 median %.4f over %zu in-gamut pixels of %zu\n", method, median(de), de.size(),
                    ir.size());
        EXPECT_LE(median(de), kRoundTripMedianDe00) << method;
    }
}

TEST(TexturePipeline, IdentityEditsAreBitIdenticalAndRealEditsTouchOnlyTheirMap) {
    testing::TempDir dir;
    const Fixture& f = fixture();
    const std::string in = dir.file("face.exr"), maps = dir.file("maps.exr");
    write_face(in, 24, 20, *f.forward);
    TextureInvertOptions o;
    o.progress = false;
    invert_texture(*f.inverter(), in, maps, o);
    EditOptions e;
    e.edits = {parse_param_edit("melanin", "x1"), parse_param_edit("blood", "+0"), parse_param_edit("oxygenation", "-0")};
    const std::string same = dir.file("same.exr");
    edit_maps(*f.forward, maps, same, e);
    LayeredExrReader a(maps), b(same);
    ASSERT_EQ(a.channel_names(), b.channel_names());
    for (const auto& name : a.channel_names()) {
        const auto va = read_channel(maps, name), vb = read_channel(same, name);
        EXPECT_EQ(std::memcmp(va.data(), vb.data(), va.size() * sizeof(float)), 0) << name;
        EXPECT_EQ(a.channel_is_half(name), b.channel_is_half(name)) << name;
    }
    // x1.3 melanin: melanin scales (clamped to the table range), nothing else changes.
    EditOptions t;
    t.edits = {parse_param_edit("melanin", "x1.3")};
    const std::string tan = dir.file("tan.exr");
    edit_maps(*f.forward, maps, tan, t);
    const auto m0 = read_channel(maps, kParamLayers[0]), m1 = read_channel(tan, kParamLayers[0]);
    const double hi = f.forward->table().grid.axes[0].max;
    for (size_t i = 0; i < m0.size(); ++i) {
        // Both HALF-stored: the expected value rounds to HALF too (relative 2^-11).
        const double want = std::min(hi, 1.3 * double(m0[i]));
        EXPECT_NEAR(m1[i], want, want * 0x1p-10) << i;
    }
    for (const auto& name : a.channel_names())
        if (name != kParamLayers[0]) {
            EXPECT_EQ(read_channel(maps, name), read_channel(tan, name)) << name;
        }
    EXPECT_NE(LayeredExrReader(tan).attribute(kAttrEdits).find("melanin x1.3"), std::string::npos);
    EXPECT_THROW(parse_param_edit("melanin", "1.3"), std::invalid_argument);
    EXPECT_THROW(parse_param_edit("freckles", "x2"), std::invalid_argument);
    EXPECT_THROW(preset_edits("sunburn"), std::invalid_argument);
}

TEST(TexturePipeline, BadPixelsAreFlaggedNeverFatal) {
    testing::TempDir dir;
    const Fixture& f = fixture();
    const std::string in = dir.file("bad.exr"), maps = dir.file("maps.exr");
    // The issue's list: (0,0,1), (0,0,0), (1,1,1), negative, NaN, Inf, 1e6; then a good skin colour.
    const float px[][3] = {{0, 0, 1}, {0, 0, 0}, {1, 1, 1}, {-0.2f, 0.1f, 0.1f}, {NAN, 0.2f, 0.1f},
                           {INFINITY, 0.2f, 0.1f}, {1e6f, 1e6f, 1e6f}, {0.35f, 0.22f, 0.16f}};
    const int w = 8;
    std::vector<float> planes(3 * w);
    for (int i = 0; i < w; ++i)
        for (int c = 0; c < 3; ++c) planes[size_t(c) * w + i] = px[i][c];
    {
        LayeredExrWriter wr(in, {0, 0, w - 1, 0}, {{"R"}, {"G"}, {"B"}});
        wr.write_rows(1, {planes.data(), planes.data() + w, planes.data() + 2 * w});
        wr.commit();
    }
    for (const char* method : {"cache", "flann"}) {
        TextureInvertOptions o;
        o.progress = false;
        const TextureInvertSummary s = invert_texture(*f.inverter(method), in, maps, o);
        EXPECT_EQ(s.non_finite, 2u);
        EXPECT_EQ(s.non_positive, 3u);  // (0,0,1), (0,0,0) and the negative one
        const auto gamut = read_channel(maps, kInGamutLayer);
        for (int i = 0; i < 7; ++i) EXPECT_EQ(gamut[size_t(i)], 0.0f) << method << " pixel " << i;
        EXPECT_EQ(gamut[7], 1.0f) << method << ": a skin colour is in gamut";
        LayeredExrReader r(maps);
        for (const auto& name : r.channel_names())
            for (float v : read_channel(maps, name))
                if (name.rfind("albedo.", 0) != 0 && name != "R" && name != "G" && name != "B") {  // the input, passed through
                    EXPECT_TRUE(std::isfinite(v)) << method << " " << name;
                }
    }
}

TEST(TexturePipeline, MaskedOutPixelsPassThroughAndBandsAndLightsMatchTheSpectra) {
    testing::TempDir dir;
    const Fixture& f = fixture();
    const std::string in = dir.file("face.exr"), maps = dir.file("maps.exr"), mask = dir.file("mask.exr");
    const int w = 16, h = 12;
    write_face(in, w, h, *f.forward);
    std::vector<float> m(size_t(w) * h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) m[size_t(y) * w + x] = x < 4 ? 0.0f : 1.0f;
    {
        LayeredExrWriter wr(mask, {0, 0, w - 1, h - 1}, {{"Y"}});
        wr.write_rows(h, {m.data()});
        wr.commit();
    }
    TextureInvertOptions o;
    o.progress = false;
    o.mask_path = mask;
    const TextureInvertSummary s = invert_texture(*f.inverter(), in, maps, o);
    EXPECT_EQ(s.inverted, size_t(w - 4) * h);
    const auto fm = read_channel(maps, kMaskLayer), mel = read_channel(maps, kParamLayers[0]);
    EXPECT_EQ(fm[0], 0.0f);
    EXPECT_EQ(mel[0], 0.0f);
    EXPECT_EQ(fm[5], 1.0f);

    ReconstructOptions r;
    r.progress = false;
    r.bands_nm = {850, 941};
    r.illuminants = {"A"};
    const std::string back = dir.file("back.exr");
    reconstruct_albedo(*f.forward, maps, back, r);
    // Masked-out pixels: the input albedo, exactly.
    EXPECT_EQ(read_channel(back, "R")[0], read_channel(in, "R")[0]);
    // Bands and the illuminant-A render against the double reference path: spectrum(),
    // linear interpolation at the band, a ColorMatcher under A. The batch path is float
    // (forward_map.h: within 1e-5 relative), the maps HALF: 2e-3 relative covers both.
    const auto b850 = read_channel(back, "band_850nm.Y"), b941 = read_channel(back, "band_941nm.Y");
    const auto ar = read_channel(back, "render_A.R"), ag = read_channel(back, "render_A.G"), ab = read_channel(back, "render_A.B");
    const auto occ = read_channel(maps, kOcclusionLayer);
    std::vector<std::vector<float>> p;
    for (const char* name : kParamLayers) p.push_back(read_channel(maps, name));
    const auto& wl = f.forward->table().wavelengths_nm;
    ColorMatcher a(wl, "A", "2");
    for (size_t i = 5; i < m.size(); i += 17) {
        const SkinParams sp{p[0][i], p[1][i], p[2][i], p[3][i], p[4][i]};
        const auto spec = f.forward->spectrum(sp);
        auto at = [&](double nm) {
            const size_t k = size_t(std::upper_bound(wl.begin(), wl.end(), nm) - wl.begin()) - 1;
            const double t = (nm - wl[k]) / (wl[k + 1] - wl[k]);
            return occ[i] * (spec[k] * (1 - t) + spec[k + 1] * t);
        };
        EXPECT_NEAR(b850[i], at(850), 2e-3 * at(850)) << i;
        EXPECT_NEAR(b941[i], at(941), 2e-3 * at(941)) << i;
        const Eigen::Vector3d lit = occ[i] * xyz_to_linear_srgb(a.xyz(spec));
        EXPECT_NEAR(ar[i], lit[0], 2e-3 * std::fabs(lit[0]) + 1e-6) << i;
        EXPECT_NEAR(ag[i], lit[1], 2e-3 * std::fabs(lit[1]) + 1e-6) << i;
        EXPECT_NEAR(ab[i], lit[2], 2e-3 * std::fabs(lit[2]) + 1e-6) << i;
    }
    // Bad options name what is wrong.
    ReconstructOptions bad = r;
    bad.bands_nm = {1200};
    EXPECT_THROW(reconstruct_albedo(*f.forward, maps, dir.file("x.exr"), bad), std::invalid_argument);
    EXPECT_FALSE(fs::exists(dir.file("x.exr")));
    EXPECT_EQ(parse_band_list("700:1000:100"), (std::vector<double>{700, 800, 900, 1000}));
    EXPECT_THROW(parse_band_list("850,abc"), std::invalid_argument);
}

TEST(TexturePipeline, CacheTexturePathMatchesThePerColourCachePath) {
    const Fixture& f = fixture();
    std::mt19937_64 rng(11);
    const int n = 400;
    std::vector<float> rgb(3 * n);
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d c = f.forward->color(testing::random_typical(rng)).rgb_linear;
        for (int k = 0; k < 3; ++k) rgb[3 * i + k] = float(c[k]);
    }
    std::vector<InverseResult> fast(n);
    InverterStats stats;
    invert_with_cache(f.inverse, f.cache, CacheRefine::never, rgb.data(), n, fast.data(), 0.1, &stats);
    EXPECT_EQ(stats.taken + stats.misses, size_t(n));
    for (int i = 0; i < n; ++i) {
        if (!(fast[size_t(i)].residual_de00 < kInvalidResidual)) continue;
        const Eigen::Vector3d c(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
        const InverseResult ref = f.cache.invert(f.inverse, c, CacheRefine::never, true);
        const auto a = params_to_array(fast[size_t(i)].params), b = params_to_array(ref.params);
        // Same interpolation, float vs double accumulation and forward path: 1e-4 relative.
        for (int d = 0; d < kParamCount; ++d) EXPECT_NEAR(a[size_t(d)], b[size_t(d)], 1e-4 * std::fabs(b[size_t(d)])) << i;
        EXPECT_NEAR(fast[size_t(i)].residual_de00, ref.residual_de00, 2e-3) << i;
        for (int d = 0; d < kParamCount; ++d)
            EXPECT_NEAR(fast[size_t(i)].uncertainty[size_t(d)], ref.uncertainty[size_t(d)],
                        1e-4 * std::fabs(ref.uncertainty[size_t(d)]) + 1e-7);
    }
    // refine = untrusted: every residual <= max(the refine threshold, the per-colour path's).
    std::vector<InverseResult> refined(n);
    invert_with_cache(f.inverse, f.cache, CacheRefine::untrusted, rgb.data(), n, refined.data());
    for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d c(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
        const InverseResult ref = f.cache.invert(f.inverse, c, CacheRefine::untrusted, true);
        EXPECT_LE(refined[size_t(i)].residual_de00, std::max(0.1, ref.residual_de00) + 1e-6) << i;
    }
}

}  // namespace
}  // namespace skinspace
