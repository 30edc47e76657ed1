// inverse_closure_tool: issue 4 inverse acceptance figures on a table.
//
// usage: inverse_closure_tool [TABLE=lut/default.h5] [--tones N=2000] [--space chroma|log_rgb|linear_rgb|lab|all]
//                             [--occlusion-weight W] [--occlusion-center O] [--k K]
//                             [--prior-weights w1,w2,w3,w4,w5] [--iterations N] [--no-staged]
//                             [--no-uncertainty] [--ramp-dump CSV]
//                             [--no-oracle] [--no-texture] [--stage-two-de D]
//                             [--no-closure-stage] [--closure-scale S] [--sets-only]
//                             [--prior table|typical]
//
// --prior: the inverse's prior (inverse_map.h; default table: the table's skin prior when its
// model has one). The held-out tones below are drawn from the typical box either way, so with a
// skin-prior table `--prior typical` gives the figures of the prior the tones come from.
//
// Held-out tones: random off-grid parameters, uniform in the warped coordinates within the
// MODEL.md typical-skin ranges (fixed seed), rgb = ForwardMap colour (so closure measures the
// inverse alone, not the table's MC noise). Prints:
//   closure    dE00(forward(inverse(rgb)), rgb), occlusion 1       (target median <= 0.05, p99 <= 0.3)
//   occlusion  the same tones times o ~ U[0.3, 1]: median |o_est - o| (<= 0.05) and median
//              relative melanin error (<= 0.15)
//   ramp       1000 steps between two skin colours: max step / median step per parameter (<= 5)
//   bad input  (0,0,1), (0,0,0), (1,1,1), negative, NaN, Inf, 1e6: finite outputs, in_gamut
//   speed      colours/s of invert_batch on this machine's OpenMP threads
//   tone sets  (issue 13) closure dE00 median / p99 / max, median relative melanin error and
//              median |o error| on 2000 tones uniform over the full table ranges (warped axes)
//              and on 2000 off-typical tones (eumelanin ratio, oxygenation U(0.5, 0.95), thickness
//              20-300 um; inverse/typical_tones.h), each at o = 1 and o ~ U[0.3, 1]
//              (targets: closure median <= 0.01, p99 <= 0.05).
// --no-closure-stage: the fit without its closure stage (closure_prior_scale 1: the fit before
// issue 13), for before / after figures. --sets-only: only the tone sets.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "core/paths.h"
#include "inverse/inverse_map.h"
#include "inverse/typical_tones.h"
#include "table/table_io.h"

using namespace skinspace;

namespace {

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    double pos = q * (v.size() - 1);
    size_t i = size_t(pos);
    return i + 1 < v.size() ? v[i] + (pos - i) * (v[i + 1] - v[i]) : v[i];
}

}  // namespace

int main(int argc, char** argv) try {
    std::string path = default_table_path(), space = "chroma";
    size_t n = 2000;
    InverseOptions base;
    std::string ramp_dump;
    bool oracle = true, texture = true, sets_only = false;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
            return argv[++i];
        };
        if (a == "--tones") n = std::stoul(next());
        else if (a == "--space") space = next();
        else if (a == "--occlusion-weight") base.prior.occlusion_weight = std::stod(next());
        else if (a == "--k") base.k = std::stoi(next());
        else if (a == "--occlusion-center") base.prior.occlusion_center = std::stod(next());
        else if (a == "--iterations") base.max_iterations = std::stoi(next());
        else if (a == "--no-staged") base.prior.staged = false;
        else if (a == "--no-uncertainty") base.uncertainty = false;
        else if (a == "--ramp-dump") ramp_dump = next();
        else if (a == "--no-oracle") oracle = false;
        else if (a == "--stage-two-de") base.prior.stage_two_de76 = std::stod(next());
        else if (a == "--no-texture") texture = false;
        else if (a == "--no-closure-stage") base.prior.closure_prior_scale = 1;
        else if (a == "--closure-scale") base.prior.closure_prior_scale = std::stod(next());
        else if (a == "--sets-only") sets_only = true;
        else if (a == "--prior") base.prior_source = parse_prior_source(next());
        else if (a == "--prior-weights") {
            std::string v = next();
            size_t pos = 0;
            for (int d = 0; d < 5; ++d) {
                size_t used = 0;
                base.prior.weight[d] = std::stod(v.substr(pos), &used);
                pos += used + 1;
            }
        }
        else if (!a.empty() && a[0] == '-') throw std::invalid_argument("unknown option " + a);
        else path = a;
    }
    auto table = std::make_shared<const SkinTable>(read_table(path, TableReadOptions{false}));
    auto forward = std::make_shared<const ForwardMap>(table);
    std::printf("table %s: %zu nodes; %zu held-out typical tones; %d threads\nprior: %s\n", path.c_str(),
                table->nodes(), n, omp_get_max_threads(), describe_prior(*table, base.prior_source).c_str());
    std::vector<std::string> spaces = space == "all" ? std::vector<std::string>{"linear_rgb", "log_rgb", "lab", "chroma"}
                                                     : std::vector<std::string>{space};
    auto tones = typical_tones(*forward, n, 20240);
    std::vector<float> rgb(3 * n), rgb_occ(3 * n);
    std::vector<double> occ(n);
    std::mt19937_64 orng(99);
    std::uniform_real_distribution<double> O(0.3, 1.0);
    for (size_t i = 0; i < n; ++i) {
        ForwardColor c = forward->color(tones[i]);
        occ[i] = O(orng);
        for (int k = 0; k < 3; ++k) {
            rgb[3 * i + k] = float(c.rgb_linear[k]);
            rgb_occ[3 * i + k] = float(occ[i] * c.rgb_linear[k]);
        }
    }
    if (sets_only) spaces.clear();
    for (const std::string& s : spaces) {
        InverseOptions opt = base;
        opt.knn_space = parse_knn_space(s);
        auto t0 = std::chrono::steady_clock::now();
        InverseMap inv(forward, opt);
        double build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::vector<InverseResult> res(n), res_occ(n);
        t0 = std::chrono::steady_clock::now();
        inv.invert_batch(rgb.data(), n, res.data());
        double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        t0 = std::chrono::steady_clock::now();
        inv.invert_batch(rgb_occ.data(), n, res_occ.data());
        double secs_occ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::vector<double> de, de_start, oerr, merr, merr1, berr, de_occ;
        bool in_range = true;
        for (size_t i = 0; i < n; ++i) {
            // Closure through the forward map, recomputed here (not trusting residual_de00).
            ForwardColor back = forward->color(res[i].params);
            Eigen::Vector3d lab_in = forward->color(tones[i]).lab;
            Eigen::Vector3d lab_fit = xyz_to_lab(res[i].occlusion * back.xyz, forward->white_xyz());
            de.push_back(ciede2000(lab_fit, lab_in));
            in_range = in_range && !back.clamped && res[i].occlusion > 0 && res[i].occlusion <= 1;
            oerr.push_back(std::abs(res_occ[i].occlusion - occ[i]));
            merr.push_back(std::abs(res_occ[i].params.melanin - tones[i].melanin) / tones[i].melanin);
            merr1.push_back(std::abs(res[i].params.melanin - tones[i].melanin) / tones[i].melanin);
            berr.push_back(std::abs(res_occ[i].params.blood - tones[i].blood) / tones[i].blood);
            de_occ.push_back(res_occ[i].residual_de00);
            in_range = in_range && !forward->color(res_occ[i].params).clamped;
        }
        std::printf("\n[%s] index %zu points (build %.2f s)\n", s.c_str(), inv.index().size(), build_s);
        std::printf("  closure dE00: median %.4f  p99 %.4f  max %.4f   (targets 0.05 / 0.3)  params in range: %s\n",
                    quantile(de, 0.5), quantile(de, 0.99), quantile(de, 1), in_range ? "yes" : "NO");
        std::printf("  occlusion o~U[0.3,1]: median |o_est-o| %.4f (target 0.05), p90 %.4f; median rel. melanin error %.3f "
                    "(target 0.15)\n",
                    quantile(oerr, 0.5), quantile(oerr, 0.9), quantile(merr, 0.5));
        std::printf("  occluded tones: residual dE00 median %.4f p99 %.4f; median rel. blood error %.3f; "
                    "median rel. melanin error at o = 1 (no darkening) %.3f\n",
                    quantile(de_occ, 0.5), quantile(de_occ, 0.99), quantile(berr, 0.5), quantile(merr1, 0.5));
        if (oracle) {
            // Oracle start: the fit started at the true parameters. Its errors are those of the
            // prior alone (identifiability), not of the search.
            std::vector<double> oe, me;
            for (size_t i = 0; i < n; ++i) {
                WarpedParams u = forward->to_warped(tones[i]);
                FitVector x0;
                for (int d = 0; d < kParamCount; ++d) x0[d] = u[d];
                x0[kParamCount] = std::log(occ[i]);
                InverseResult r = inv.invert_from(Eigen::Vector3d(rgb_occ[3 * i], rgb_occ[3 * i + 1], rgb_occ[3 * i + 2]), x0);
                oe.push_back(std::abs(r.occlusion - occ[i]));
                me.push_back(std::abs(r.params.melanin - tones[i].melanin) / tones[i].melanin);
            }
            std::printf("  oracle start (fit from the truth): median |o_est-o| %.4f, median rel. melanin error %.3f\n",
                        quantile(oe, 0.5), quantile(me, 0.5));
        }
        if (texture) {
            // A texture: 1M pixels drawn from the n occluded colours (repeats, as in real albedo
            // maps). invert_batch inverts each distinct colour once (exact-colour hash).
            const size_t pixels = 1000000;
            std::vector<float> tex(3 * pixels);
            std::mt19937_64 trng(7);
            std::uniform_int_distribution<size_t> pick(0, n - 1);
            for (size_t i = 0; i < pixels; ++i) {
                size_t j = pick(trng);
                for (int k = 0; k < 3; ++k) tex[3 * i + k] = rgb_occ[3 * j + k];
            }
            std::vector<InverseResult> tres(pixels);
            auto t1 = std::chrono::steady_clock::now();
            inv.invert_batch(tex.data(), pixels, tres.data());
            double ts = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
            std::printf("  texture: %zu pixels with <= %zu distinct colours: %.3g pixels/s\n", pixels, n, pixels / ts);
        }
        std::printf("  speed: %.3g colours/s (FLANN + refine%s), occluded set %.3g colours/s\n", n / secs,
                    opt.uncertainty ? " + uncertainty" : "", n / secs_occ);
    }
    // Ramp smoothness and bad inputs with the default space.
    InverseOptions opt = base;
    opt.knn_space = parse_knn_space(spaces.size() == 1 ? spaces[0] : "chroma");
    InverseMap inv(forward, opt);
    {
        // Issue 13 tone sets: colours from the forward map (so an exact solution exists), closure
        // recomputed here through the forward map.
        const std::pair<const char*, ToneBox> sets[] = {{"full table ranges", full_range_box()},
                                                        {"off-typical (phi, oxy U(0.5,0.95), 20-300 um)", off_typical_box()}};
        std::printf("\ntone sets (issue 13; closure targets median <= 0.01, p99 <= 0.05 dE00)%s:\n",
                    opt.prior.closure_prior_scale < 1 ? "" : " WITHOUT the closure stage");
        for (const auto& [name, box] : sets) {
            auto set = box_tones(*forward, 2000, 4242, box);
            std::mt19937_64 srng(98);
            std::uniform_real_distribution<double> O(0.3, 1.0);
            for (int occluded = 0; occluded < 2; ++occluded) {
                std::vector<float> c(3 * set.size());
                std::vector<double> o_true(set.size(), 1.0);
                for (size_t i = 0; i < set.size(); ++i) {
                    if (occluded) o_true[i] = O(srng);
                    Eigen::Vector3d v = o_true[i] * forward->color(set[i]).rgb_linear;
                    for (int k = 0; k < 3; ++k) c[3 * i + k] = float(v[k]);
                }
                std::vector<InverseResult> r(set.size());
                auto t1 = std::chrono::steady_clock::now();
                inv.invert_batch(c.data(), set.size(), r.data());
                double ts = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
                std::vector<double> de, me, oe;
                size_t above = 0;
                for (size_t i = 0; i < set.size(); ++i) {
                    Eigen::Vector3d lab_in = xyz_to_lab(o_true[i] * forward->color(set[i]).xyz, forward->white_xyz());
                    Eigen::Vector3d lab_fit = xyz_to_lab(r[i].occlusion * forward->color(r[i].params).xyz, forward->white_xyz());
                    de.push_back(ciede2000(lab_fit, lab_in));
                    above += de.back() > 0.1;
                    me.push_back(std::abs(r[i].params.melanin - set[i].melanin) / set[i].melanin);
                    oe.push_back(std::abs(r[i].occlusion - o_true[i]));
                }
                std::printf("  %s, o %s: closure dE00 median %.4f p99 %.4f max %.4f (> 0.1: %.1f %%); median rel. melanin "
                            "error %.3f, median |o error| %.4f; %.3g colours/s\n",
                            name, occluded ? "~U[0.3,1]" : "= 1", quantile(de, 0.5), quantile(de, 0.99), quantile(de, 1),
                            100.0 * double(above) / double(set.size()), quantile(me, 0.5), quantile(oe, 0.5),
                            double(set.size()) / ts);
            }
        }
    }
    if (sets_only) return 0;
    {
        const SkinRamp ramp = acceptance_ramp();
        Eigen::Vector3d ca = forward->color(ramp.light).rgb_linear, cb = forward->color(ramp.dark).rgb_linear;
        const int steps = 1000;
        std::vector<std::array<double, 6>> curve;
        std::vector<double> ramp_residual;
        for (int i = 0; i <= steps; ++i) {
            InverseResult r = inv.invert(ca + (cb - ca) * (double(i) / steps));
            auto p = params_to_array(r.params);
            curve.push_back({p[0], p[1], p[2], p[3], p[4], r.occlusion});
            ramp_residual.push_back(r.residual_de00);
        }
        if (!ramp_dump.empty()) {
            FILE* fp = std::fopen(ramp_dump.c_str(), "w");
            if (!fp) throw std::runtime_error("cannot write " + ramp_dump);
            for (size_t i = 0; i < curve.size(); ++i) {
                const auto& c = curve[i];
                std::fprintf(fp, "%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", c[0], c[1], c[2], c[3], c[4], c[5],
                             ramp_residual[i]);
            }
            std::fclose(fp);
        }
        std::printf("\nramp (1000 steps): max step / median step per parameter (target <= 5):");
        for (int d = 0; d < 6; ++d) {
            std::vector<double> st;
            for (int i = 0; i < steps; ++i) st.push_back(std::abs(curve[i + 1][d] - curve[i][d]));
            double med = quantile(st, 0.5), mx = quantile(st, 1);
            std::printf(" %s %.2f", d < kParamCount ? kParamNames[size_t(d)] : kOcclusionName, med > 0 ? mx / med : (mx == 0 ? 0.0 : INFINITY));
        }
        std::printf("\n");
    }
    {
        std::printf("\nbad inputs:\n");
        double inf = INFINITY, nan = NAN;
        std::vector<Eigen::Vector3d> bad = {{0, 0, 1}, {0, 0, 0}, {1, 1, 1}, {-0.1, 0.2, 0.3}, {nan, 0.2, 0.2},
                                            {inf, 0.2, 0.2}, {1e6, 1e6, 1e6}};
        for (const auto& c : bad) {
            InverseResult r = inv.invert(c);
            auto p = params_to_array(r.params);
            bool finite = std::isfinite(r.occlusion) && std::isfinite(r.residual_de00);
            for (double v : p) finite = finite && std::isfinite(v);
            std::printf("  (%g, %g, %g): finite %s, in_gamut %d, residual %.3g, o %.3g\n", c[0], c[1], c[2],
                        finite ? "yes" : "NO", int(r.in_gamut), r.residual_de00, r.occlusion);
        }
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "inverse_closure_tool: error: %s\n", e.what());
    return 1;
}
