// Issue 5 acceptance of the shipped MLP (lut/default_mlp.bin on lut/default.h5): closure on
// held-out typical tones, decoder spectra vs the table's node spectra, and smoothness (total
// variation of melanin and blood) on the 1000-step ramp of inverse/typical_tones.h (acceptance_ramp) and on the
// demo face, against the FLANN inverse. Slow suite (ctest -L slow). The full report, with the
// decoder closure, occlusion split and timings: tools/bench/mlp_accuracy_tool.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <vector>

#include "core/paths.h"
#include "image/demo.h"
#include "image/demo_face.h"
#include "inverse/maps_csv.h"
#include "inverse/typical_tones.h"
#include "inverse/mlp_invert.h"
#include "mlp/train_mlp.h"

namespace skinspace {
namespace {

// Issue 5 targets.
constexpr double kClosureMedianDe00 = 0.3;
constexpr double kClosureP99De00 = 1.5;
constexpr double kSpectralRmsMedian = 0.005;

const InverseMap& inverse() {
    static const InverseMap inv(std::make_shared<const ForwardMap>(load_map_table(default_table_path())));
    return inv;
}
const SkinMlp& mlp() {
    static const SkinMlp m = SkinMlp::load(mlp_path_for(default_table_path()), &inverse().forward().table());
    return m;
}

double quantile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    const double pos = q * double(v.size() - 1);
    const size_t i = size_t(pos);
    return i + 1 < v.size() ? v[i] + (pos - double(i)) * (v[i + 1] - v[i]) : v[i];
}

TEST(MlpAccuracy, ClosureOnHeldOutTypicalTones) {
    const ForwardMap& f = inverse().forward();
    // Seed 20240 (training draws from mc::Rng streams of its own seed).
    const std::vector<SkinParams> tones = typical_tones(f, 2000, 20240);
    std::vector<ForwardColor> col(tones.size());
    f.colors(tones.data(), tones.size(), col.data());
    std::vector<float> rgb;
    for (const auto& c : col)
        for (int k = 0; k < 3; ++k) rgb.push_back(float(c.rgb_linear[k]));
    std::vector<InverseResult> r(tones.size());
    mlp_invert(mlp(), f, rgb.data(), r.size(), r.data());
    std::vector<double> de;
    for (const auto& x : r) de.push_back(x.residual_de00);
    const double med = quantile(de, 0.5), p99 = quantile(de, 0.99);
    std::printf("mlp closure dE00 (2000 held-out typical tones, o = 1): median %.4f p99 %.4f\n", med, p99);
    EXPECT_LE(med, kClosureMedianDe00);
    EXPECT_LE(p99, kClosureP99De00);
}

TEST(MlpAccuracy, DecoderSpectraMatchTableNodes) {
    const SkinTable& t = inverse().forward().table();
    const Grid& g = t.grid;
    std::mt19937_64 rng(777);
    std::vector<double> rms;
    const size_t W = t.wavelengths();
    std::vector<float> dec(W), ref(W), lnrgb(3);
    while (rms.size() < 1000) {
        std::array<double, 5> a;
        size_t node = 0;
        bool typical = true;
        const FitPrior prior;
        for (int d = 0; d < 5; ++d) {
            const int k = int(rng() % uint64_t(g.axes[size_t(d)].nodes));
            a[size_t(d)] = g.axes[size_t(d)].values()[size_t(k)];
            node = node * size_t(g.axes[size_t(d)].nodes) + size_t(k);
            typical = typical && a[size_t(d)] >= prior.typical_min[size_t(d)] - 1e-9 &&
                      a[size_t(d)] <= prior.typical_max[size_t(d)] + 1e-9;
        }
        if (!typical) continue;
        const SkinParams p = array_to_params(a);
        mlp().decode_params(&p, 1, lnrgb.data(), dec.data());
        t.spectrum(node, ref.data());
        double s = 0;
        for (size_t w = 0; w < W; ++w) s += double(dec[w] - ref[w]) * double(dec[w] - ref[w]);
        rms.push_back(std::sqrt(s / double(W)));
    }
    const double med = quantile(rms, 0.5);
    std::printf("decoder spectral RMS vs table nodes (1000 typical nodes): median %.5f p99 %.5f\n", med,
                quantile(rms, 0.99));
    EXPECT_LE(med, kSpectralRmsMedian);
}

TEST(MlpAccuracy, RampIsSmootherThanFlann) {
    const ForwardMap& f = inverse().forward();
    SkinRamp ramp = acceptance_ramp();
    // The ramp's other parameters and its occlusion where the inverse's prior centres skin (the
    // shipped table's skin prior; MODEL.md's defaults on a typical-prior table).
    const FitPrior& prior = inverse().options().prior;
    for (SkinParams* p : {&ramp.light, &ramp.dark}) {
        p->eumelanin_ratio = prior.center_value[1];
        p->oxygenation = prior.center_value[3];
    }
    const double o_ramp = std::min(1.0, prior.occlusion_center);
    const Eigen::Vector3d ca = o_ramp * f.color(ramp.light).rgb_linear, cb = o_ramp * f.color(ramp.dark).rgb_linear;
    std::vector<float> rgb;
    std::vector<InverseResult> flann;
    for (int i = 0; i <= 1000; ++i) {
        const Eigen::Vector3d c = ca + (cb - ca) * (i / 1000.0);
        for (int k = 0; k < 3; ++k) rgb.push_back(float(c[k]));
        flann.push_back(inverse().invert(c));
    }
    std::vector<InverseResult> m(flann.size()), mf(flann.size());
    mlp_invert(mlp(), f, rgb.data(), m.size(), m.data());
    mlp_invert_refined(mlp(), inverse(), rgb.data(), mf.size(), mf.data());
    auto tv = [](const std::vector<InverseResult>& r, bool blood) {
        double s = 0;
        for (size_t i = 0; i + 1 < r.size(); ++i)
            s += std::abs(blood ? r[i + 1].params.blood - r[i].params.blood : r[i + 1].params.melanin - r[i].params.melanin);
        return s;
    };
    std::printf("ramp TV melanin / blood: flann %.4f / %.4f, mlp %.4f / %.4f, mlp+fit %.4f / %.4f\n", tv(flann, false),
                tv(flann, true), tv(m, false), tv(m, true), tv(mf, false), tv(mf, true));
    EXPECT_LT(tv(m, false), tv(flann, false));
    EXPECT_LT(tv(m, true), tv(flann, true));
    EXPECT_LT(tv(mf, false), tv(flann, false));
    EXPECT_LT(tv(mf, true), tv(flann, true));
}

// Since the posterior-mean start (issue 4) the FLANN path is as smooth as the fit from the MLP
// start on the demo face (TV/pixel melanin / blood, measured: truth 0.00551 / 0.000453, flann
// 0.00539 / 0.000544, mlp+fit 0.00538 / 0.000550), and its closure is better (p99 0.0002 vs
// 0.0013). The MLP's smoothness advantage stays on the ramp (test above). This test keeps the
// fit from the MLP start within 2 % of the FLANN path's TV and inside the closure.
TEST(MlpAccuracy, DemoTextureFitFromTheMlpIsAsSmoothAsFlann) {
    const ForwardMap& f = inverse().forward();
    constexpr int kSize = 256;
    // The demo's face: drawn from the inverse's prior (the shipped table's skin prior).
    const FaceMaps face = synthesize_face(kSize, kSize, 1, face_skin_for_inverse(f.table(), inverse().options()));
    const size_t n = size_t(kSize) * kSize;
    std::array<const float*, kParamCount> pp;
    for (int d = 0; d < kParamCount; ++d) pp[size_t(d)] = face.params[size_t(d)].data();
    std::vector<float> rgb(3 * n);
    render_albedo(f, pp, face.occlusion.data(), n, rgb.data());
    std::vector<InverseResult> flann(n), mf(n);
    inverse().invert_batch(rgb.data(), n, flann.data());
    mlp_invert_refined(mlp(), inverse(), rgb.data(), n, mf.data());
    std::vector<InverseResult> truth(n);
    for (size_t i = 0; i < n; ++i) {
        truth[i].params.melanin = face.params[0][i];
        truth[i].params.blood = face.params[2][i];
    }
    auto tv = [&](const std::vector<InverseResult>& r, bool blood) {
        double s = 0;
        auto v = [&](size_t i) { return blood ? r[i].params.blood : r[i].params.melanin; };
        for (int y = 0; y < kSize; ++y)
            for (int x = 0; x < kSize; ++x) {
                const size_t i = size_t(y) * kSize + size_t(x);
                if (x + 1 < kSize) s += std::abs(v(i + 1) - v(i));
                if (y + 1 < kSize) s += std::abs(v(i + kSize) - v(i));
            }
        return s / double(n);
    };
    auto p99 = [](const std::vector<InverseResult>& r) {
        std::vector<double> de;
        for (const auto& x : r) de.push_back(x.residual_de00);
        return quantile(de, 0.99);
    };
    std::printf("demo face TV/pixel melanin / blood: truth %.6f / %.6f, flann %.6f / %.6f (closure p99 %.4f), mlp+fit "
                "%.6f / %.6f (closure p99 %.4f)\n",
                tv(truth, false), tv(truth, true), tv(flann, false), tv(flann, true), p99(flann), tv(mf, false),
                tv(mf, true), p99(mf));
    constexpr double kTvOverFlann = 1.02;
    for (bool blood : {false, true})
        EXPECT_LE(tv(mf, blood), kTvOverFlann * tv(flann, blood)) << (blood ? "blood" : "melanin");
    // The fit from the MLP start reaches the colour as well as the closure asks.
    constexpr double kClosureP99De00 = 0.3;
    EXPECT_LE(p99(mf), kClosureP99De00);
}

}  // namespace
}  // namespace skinspace
