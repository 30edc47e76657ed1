// mlp_accuracy_tool: the issue 5 acceptance figures of the compact MLP against the FLANN inverse.
//   mlp_accuracy_tool [TABLE [WEIGHTS [TONES]]]   (defaults lut/default.h5, lut/default_mlp.bin, 2000)
//   mlp_accuracy_tool --spectrum TABLE WEIGHTS MELANIN EUMELANIN_RATIO BLOOD OXYGENATION THICKNESS_UM
//       prints wavelength_nm,R_decoder,R_table (CSV) for one tone, to compare with `skinspace simulate`.
// Prints:
//   closure   held-out typical tones (uniform in the warped typical box, seed 20240, distinct from
//             training's mc::Rng streams), at o = 1 and o ~ U[0.3, 1]: dE00 of o * colour(params)
//             through the table's forward map vs the input (median, p99); also through the decoder;
//   spectra   decoder spectrum vs the table's node spectra (PCA of the Monte Carlo) at random
//             nodes of the typical box (training never sees a node: its tones are off-grid):
//             RMS over wavelengths, median and p99;
//   ramp      the 1000-step ramp of inverse/typical_tones.h (acceptance_ramp): total variation
//             sum |p_{i+1} - p_i| of melanin and blood and the ramp closure, mlp vs flann;
//   texture   the demo face (synthesize_face + render_albedo, 256 px): mean |neighbour
//             difference| of the melanin and blood maps (anisotropic TV per pixel), closure and
//             median error vs the truth, mlp vs flann.
// Ramp and texture also show "mlp+fit" (mlp_invert_refined: the encoder's output as the start of
// the table inverse's fit), the MLP at the FLANN path's closure.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "color/cielab.h"
#include "color/ciede2000.h"
#include "color/srgb.h"
#include "core/paths.h"
#include "image/demo.h"
#include "image/demo_face.h"
#include "inverse/maps_csv.h"
#include "inverse/typical_tones.h"
#include "inverse/mlp_invert.h"
#include "mlp/train_mlp.h"

using namespace skinspace;

namespace {

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    const double pos = q * double(v.size() - 1);
    const size_t i = size_t(pos);
    return i + 1 < v.size() ? v[i] + (pos - double(i)) * (v[i + 1] - v[i]) : v[i];
}

std::array<double, 5> typical_lo() { return FitPrior{}.typical_min; }
std::array<double, 5> typical_hi() { return FitPrior{}.typical_max; }

// dE00 of the decoder's colour of the encoder's output (times o) vs the input.
std::vector<double> decoder_closure(const SkinMlp& mlp, const ForwardMap& f, const std::vector<float>& rgb) {
    const size_t n = rgb.size() / 3;
    std::vector<float> fit(6 * n), lnrgb(3 * n);
    mlp.encode(rgb.data(), n, fit.data());
    std::vector<float> u(5 * n);
    for (size_t i = 0; i < n; ++i)
        for (int d = 0; d < 5; ++d) u[5 * i + size_t(d)] = fit[6 * i + size_t(d)];
    mlp.decode(u.data(), n, lnrgb.data());
    std::vector<double> de(n);
    for (size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d in(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
        Eigen::Vector3d out;
        for (int k = 0; k < 3; ++k) out[k] = std::exp(double(lnrgb[3 * i + size_t(k)]) + double(fit[6 * i + 5]));
        de[i] = ciede2000(xyz_to_lab(linear_srgb_to_xyz(out), f.white_xyz()),
                          xyz_to_lab(linear_srgb_to_xyz(in), f.white_xyz()));
    }
    return de;
}

struct Closure {
    double med, p99;
};
Closure closure_of(const std::vector<InverseResult>& r) {
    std::vector<double> de;
    for (const auto& x : r) de.push_back(x.residual_de00);
    return {quantile(de, 0.5), quantile(de, 0.99)};
}

std::vector<InverseResult> run(const std::string& method, const InverseMap& inv, const SkinMlp& mlp,
                               const std::vector<float>& rgb) {
    std::vector<InverseResult> r(rgb.size() / 3);
    if (method == "mlp")
        mlp_invert(mlp, inv.forward(), rgb.data(), r.size(), r.data());
    else if (method == "mlp+fit")
        mlp_invert_refined(mlp, inv, rgb.data(), r.size(), r.data());
    else
        inv.invert_batch(rgb.data(), r.size(), r.data());
    return r;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        if (argc == 9 && std::string(argv[1]) == "--spectrum") {
            const ForwardMap f(load_map_table(argv[2]));
            const SkinMlp mlp = SkinMlp::load(argv[3], &f.table());
            std::array<double, kParamCount> a;
            for (int d = 0; d < kParamCount; ++d) a[size_t(d)] = std::atof(argv[4 + d]);
            const SkinParams p = array_to_params(a);
            std::vector<float> dec(f.table().wavelengths()), lnrgb(3);
            mlp.decode_params(&p, 1, lnrgb.data(), dec.data());
            const std::vector<double> ref = f.spectrum(p);
            std::printf("wavelength_nm,R_decoder,R_table\n");
            for (size_t w = 0; w < dec.size(); ++w)
                std::printf("%.9g,%.9g,%.9g\n", f.table().wavelengths_nm[w], dec[w], ref[w]);
            return 0;
        }
        const std::string table_path = argc > 1 ? argv[1] : default_table_path();
        const std::string weights = argc > 2 ? argv[2] : mlp_path_for(table_path);
        const size_t tones_n = argc > 3 ? size_t(std::atol(argv[3])) : 2000;
        const auto t0 = std::chrono::steady_clock::now();
        InverseMap inv(std::make_shared<const ForwardMap>(load_map_table(table_path)));
        const ForwardMap& f = inv.forward();
        const SkinMlp mlp = SkinMlp::load(weights, &f.table());
        std::printf("table %s, weights %s (trained %.1f s, seed %llu)\n", table_path.c_str(), weights.c_str(),
                    mlp.provenance.train_seconds, (unsigned long long)mlp.provenance.seed);

        // Closure on held-out typical tones.
        const auto tones = typical_tones(f, tones_n, 20240);
        std::vector<ForwardColor> col(tones.size());
        f.colors(tones.data(), tones.size(), col.data());
        std::mt19937_64 orng(99);
        std::uniform_real_distribution<double> O(0.3, 1.0);
        for (int occluded = 0; occluded < 2; ++occluded) {
            std::vector<float> rgb;
            std::vector<double> o_true;
            for (const auto& c : col) {
                const double o = occluded ? O(orng) : 1.0;
                o_true.push_back(o);
                for (int k = 0; k < 3; ++k) rgb.push_back(float(o * c.rgb_linear[k]));
            }
            const auto r = run("mlp", inv, mlp, rgb);
            const Closure c = closure_of(r);
            const auto dd = decoder_closure(mlp, f, rgb);
            std::vector<double> oerr, merr;
            for (size_t i = 0; i < r.size(); ++i) {
                oerr.push_back(std::abs(r[i].occlusion - o_true[i]));
                merr.push_back(std::abs(r[i].params.melanin - tones[i].melanin) / tones[i].melanin);
            }
            std::printf("closure mlp (%zu typical tones, %s): dE00 via table forward median %.4f p99 %.4f; via decoder "
                        "median %.4f p99 %.4f; |o error| median %.4f; melanin rel. error median %.3f\n",
                        tones.size(), occluded ? "o ~ U[0.3,1]" : "o = 1", c.med, c.p99, quantile(dd, 0.5),
                        quantile(dd, 0.99), quantile(oerr, 0.5), quantile(merr, 0.5));
        }

        // Decoder spectra vs the table's node spectra in the typical box.
        {
            const SkinTable& t = f.table();
            const Grid& g = t.grid;
            const auto lo = typical_lo(), hi = typical_hi();
            std::mt19937_64 rng(777);
            std::vector<size_t> nodes;
            std::vector<SkinParams> p;
            while (nodes.size() < 2000) {
                std::array<int, 5> idx;
                std::array<double, 5> a;
                bool inside = true;
                for (int d = 0; d < 5; ++d) {
                    idx[size_t(d)] = int(rng() % uint64_t(g.axes[size_t(d)].nodes));
                    a[size_t(d)] = g.axes[size_t(d)].values()[size_t(idx[size_t(d)])];
                    inside = inside && a[size_t(d)] >= lo[size_t(d)] - 1e-9 && a[size_t(d)] <= hi[size_t(d)] + 1e-9;
                }
                if (!inside) continue;
                size_t node = 0;
                for (int d = 0; d < 5; ++d) node = node * size_t(g.axes[size_t(d)].nodes) + size_t(idx[size_t(d)]);
                nodes.push_back(node);
                p.push_back(array_to_params(a));
            }
            const size_t W = t.wavelengths();
            std::vector<float> dec(nodes.size() * W), lnrgb(nodes.size() * 3), ref(W);
            mlp.decode_params(p.data(), p.size(), lnrgb.data(), dec.data());
            std::vector<double> rms, de;
            for (size_t i = 0; i < nodes.size(); ++i) {
                t.spectrum(nodes[i], ref.data());
                double s = 0;
                for (size_t w = 0; w < W; ++w) s += double(dec[i * W + w] - ref[w]) * double(dec[i * W + w] - ref[w]);
                rms.push_back(std::sqrt(s / double(W)));
                Eigen::Vector3d rgb;
                for (int k = 0; k < 3; ++k) rgb[k] = std::exp(double(lnrgb[3 * i + size_t(k)]));
                const Eigen::Vector3d lab_ref(t.lab[3 * nodes[i]], t.lab[3 * nodes[i] + 1], t.lab[3 * nodes[i] + 2]);
                de.push_back(ciede2000(xyz_to_lab(linear_srgb_to_xyz(rgb), f.white_xyz()), lab_ref));
            }
            std::printf("decoder vs table node spectra (%zu typical-box nodes): spectral RMS median %.5f p99 %.5f; "
                        "decoder colour dE00 median %.4f p99 %.4f\n",
                        nodes.size(), quantile(rms, 0.5), quantile(rms, 0.99), quantile(de, 0.5), quantile(de, 0.99));
        }

        // Ramp.
        {
            const SkinRamp ramp = acceptance_ramp();
            const Eigen::Vector3d ca = f.color(ramp.light).rgb_linear, cb = f.color(ramp.dark).rgb_linear;
            constexpr int kSteps = 1000;
            std::vector<float> rgb;
            for (int i = 0; i <= kSteps; ++i) {
                const Eigen::Vector3d c = ca + (cb - ca) * (double(i) / kSteps);
                for (int k = 0; k < 3; ++k) rgb.push_back(float(c[k]));
            }
            for (const char* m : {"flann", "mlp", "mlp+fit"}) {
                std::vector<InverseResult> r(rgb.size() / 3);
                if (std::string(m) != "flann")
                    r = run(m, inv, mlp, rgb);
                else
                    for (size_t i = 0; i < r.size(); ++i)
                        r[i] = inv.invert(Eigen::Vector3d(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]));
                double tvm = 0, tvb = 0, maxm = 0, maxb = 0;
                for (size_t i = 0; i + 1 < r.size(); ++i) {
                    const double dm = std::abs(r[i + 1].params.melanin - r[i].params.melanin);
                    const double db = std::abs(r[i + 1].params.blood - r[i].params.blood);
                    tvm += dm;
                    tvb += db;
                    maxm = std::max(maxm, dm);
                    maxb = std::max(maxb, db);
                }
                const Closure c = closure_of(r);
                std::printf("ramp %-7s (1000 steps): TV melanin %.4f (max step %.4g), TV blood %.4f (max step %.4g); "
                            "closure dE00 median %.4f p99 %.4f\n",
                            m, tvm, maxm, tvb, maxb, c.med, c.p99);
            }
        }

        // Demo texture.
        {
            constexpr int kSize = 256;
            const FaceMaps face = synthesize_face(kSize, kSize, 1);
            const size_t n = size_t(kSize) * kSize;
            std::array<const float*, kParamCount> pp;
            for (int d = 0; d < kParamCount; ++d) pp[size_t(d)] = face.params[size_t(d)].data();
            std::vector<float> rgb(3 * n);
            render_albedo(f, pp, face.occlusion.data(), n, rgb.data());
            for (const char* m : {"flann", "mlp", "mlp+fit"}) {
                const auto t1 = std::chrono::steady_clock::now();
                const auto r = run(m, inv, mlp, rgb);
                const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
                auto tv = [&](auto get) {
                    double s = 0;
                    for (int y = 0; y < kSize; ++y)
                        for (int x = 0; x < kSize; ++x) {
                            const size_t i = size_t(y) * kSize + size_t(x);
                            if (x + 1 < kSize) s += std::abs(get(r[i + 1]) - get(r[i]));
                            if (y + 1 < kSize) s += std::abs(get(r[i + kSize]) - get(r[i]));
                        }
                    return s / double(n);
                };
                const double tvm = tv([](const InverseResult& x) { return x.params.melanin; });
                const double tvb = tv([](const InverseResult& x) { return x.params.blood; });
                std::vector<double> em, eb;
                for (size_t i = 0; i < n; ++i) {
                    em.push_back(std::abs(r[i].params.melanin - face.params[0][i]));
                    eb.push_back(std::abs(r[i].params.blood - face.params[2][i]));
                }
                const Closure c = closure_of(r);
                std::printf("texture %-7s (demo face %d px): TV/pixel melanin %.6f blood %.6f; closure dE00 median %.4f "
                            "p99 %.4f; |error| vs truth median melanin %.4f blood %.4f; %.2f s\n",
                            m, kSize, tvm, tvb, c.med, c.p99, quantile(em, 0.5), quantile(eb, 0.5), secs);
            }
            double tvm = 0, tvb = 0;
            for (int y = 0; y < kSize; ++y)
                for (int x = 0; x + 1 < kSize; ++x) {
                    const size_t i = size_t(y) * kSize + size_t(x);
                    tvm += std::abs(face.params[0][i + 1] - face.params[0][i]);
                    tvb += std::abs(face.params[2][i + 1] - face.params[2][i]);
                    if (y + 1 < kSize) {
                        tvm += std::abs(face.params[0][i + kSize] - face.params[0][i]);
                        tvb += std::abs(face.params[2][i + kSize] - face.params[2][i]);
                    }
                }
            std::printf("texture truth: TV/pixel melanin %.6f blood %.6f\n", tvm / double(n), tvb / double(n));
        }
        std::printf("total %.1f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "mlp_accuracy_tool: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
