// occlusion_floor_tool: the Bayes floor of the melanin / occlusion split (issue 4), next to what
// the inverse achieves, on the same tones.
//
// usage: occlusion_floor_tool [TABLE=lut/default.h5] [--draws N=1000000] [--k K=1024]
//                             [--kernel SIGMA=0.003] [--tones N=1000] [--prior table|typical]
//
// Tones: the occlusion test (formerly tests/inverse/inverse_open_slowtest.cpp; now inverse_closure_tool): typical skin
// uniform in the warped axes (seed 20240), darkened by o ~ U[0.3, 1] (seed 99). The floor: the
// exact posterior of (p, o) given the colour, under exactly that distribution as the prior,
// by importance sampling of N independent draws (seed 7): each draw of chromaticity within the
// Gaussian kernel of the colour's explains it with o_i = exp(m - m_i), weight o_i on
// [0.3, 1] (the uniform o prior in ln o). Three estimators of that posterior:
//   median  - the posterior median (minimises the expected |error| per colour),
//   mean    - the posterior mean,
//   window  - the centre of the +-0.05 window of most posterior mass (maximises the chance
//             that |o_est - o| <= 0.05, so the best any estimator can do for the median of
//             |o_est - o| over the tones; for melanin the same in ln melanin, +-0.14).
// No estimator from RGB alone can beat the window figure on these tones by more than the
// sampling noise of the draws and of the 1000-tone median.
// Then the InverseMap (default options; `--prior typical` for MODEL.md's typical box, the prior
// these tones are drawn from, on a table whose model carries its own skin prior) on the same colours.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/paths.h"
#include "inverse/inverse_map.h"
#include "inverse/knn_index.h"
#include "inverse/typical_tones.h"
#include "table/table_io.h"

using namespace skinspace;

namespace {

using Weighted = std::vector<std::pair<double, double>>;  // (value, weight)

double weighted_median(Weighted v) {
    std::sort(v.begin(), v.end());
    double total = 0, acc = 0;
    for (auto& p : v) total += p.second;
    for (auto& p : v)
        if ((acc += p.second) >= total / 2) return p.first;
    return v.back().first;
}

double best_window(Weighted v, double half_width) {
    std::sort(v.begin(), v.end());
    double best = -1, arg = v.front().first, acc = 0;
    size_t j = 0;
    for (size_t i = 0; i < v.size(); ++i) {
        acc += v[i].second;
        while (v[i].first - v[j].first > 2 * half_width) acc -= v[j++].second;
        if (acc > best) {
            best = acc;
            arg = 0.5 * (v[i].first + v[j].first);
        }
    }
    return arg;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    std::string table = default_table_path();
    size_t draws = 1000000, k = 1024, n_tones = 1000;
    double sigma = 0.003;
    InverseOptions io;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto next = [&]() -> const char* {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "occlusion_floor_tool: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--draws") draws = std::strtoull(next(), nullptr, 10);
        else if (a == "--k") k = std::strtoull(next(), nullptr, 10);
        else if (a == "--kernel") sigma = std::atof(next());
        else if (a == "--tones") n_tones = std::strtoull(next(), nullptr, 10);
        else if (a == "--prior") io.prior_source = parse_prior_source(next());
        else table = a;
    }
    auto f = std::make_shared<const ForwardMap>(
        std::make_shared<const SkinTable>(read_table(table, TableReadOptions{false})));
    const InverseMap inv(f, io);

    const auto prior = typical_tones(*f, draws, 7);
    std::vector<ForwardColor> pc(draws);
    f->colors(prior.data(), draws, pc.data());
    std::vector<float> feature(3 * draws);
    std::vector<double> ln_mean(draws);
    for (size_t i = 0; i < draws; ++i) {
        Eigen::Vector3d l = pc[i].rgb_linear.array().log();
        ln_mean[i] = l.mean();
        for (int c = 0; c < 3; ++c) feature[3 * i + c] = float(l[c] - ln_mean[i]);
    }
    const KnnIndex index(feature);

    const auto tones = typical_tones(*f, n_tones, 20240);
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> O(0.3, 1.0);
    std::vector<double> o_med, o_mean, o_win, m_med, m_mean, m_win, o_inv, m_inv;
    std::vector<size_t> nn(k);
    std::vector<float> d2(k);
    size_t empty = 0;
    for (const SkinParams& t : tones) {
        const double o = O(rng);
        const Eigen::Vector3d rgb = o * f->color(t).rgb_linear;
        const InverseResult r = inv.invert(rgb);
        o_inv.push_back(std::abs(r.occlusion - o));
        m_inv.push_back(std::abs(r.params.melanin - t.melanin) / t.melanin);
        const Eigen::Vector3d l = rgb.array().log();
        const double m = l.mean();
        float q[3];
        for (int c = 0; c < 3; ++c) q[c] = float(l[c] - m);
        const size_t got = index.knn(q, k, nn.data(), d2.data());
        Weighted os, ms, lms;
        double sw = 0, so = 0, sm = 0;
        for (size_t j = 0; j < got; ++j) {
            const size_t i = nn[j];
            const double oi = std::exp(m - ln_mean[i]);
            if (oi < 0.3 || oi > 1) continue;
            const double w = oi * std::exp(-0.5 * d2[j] / (sigma * sigma));
            os.push_back({oi, w});
            ms.push_back({prior[i].melanin, w});
            lms.push_back({std::log(prior[i].melanin), w});
            sw += w;
            so += w * oi;
            sm += w * prior[i].melanin;
        }
        if (!(sw > 0)) {
            ++empty;
            continue;
        }
        o_med.push_back(std::abs(weighted_median(os) - o));
        o_mean.push_back(std::abs(so / sw - o));
        o_win.push_back(std::abs(best_window(os, 0.05) - o));
        m_med.push_back(std::abs(weighted_median(ms) - t.melanin) / t.melanin);
        m_mean.push_back(std::abs(sm / sw - t.melanin) / t.melanin);
        m_win.push_back(std::abs(std::exp(best_window(lms, 0.14)) - t.melanin) / t.melanin);
    }
    std::printf("table %s; %zu tones at o ~ U[0.3, 1]; posterior from %zu draws (k %zu, kernel %.4f); %zu tones "
                "without draws\n",
                table.c_str(), tones.size(), draws, k, sigma, empty);
    std::printf("                      median |o_est - o|   median relative melanin error\n");
    std::printf("  posterior median    %.4f               %.4f\n", median(o_med), median(m_med));
    std::printf("  posterior mean      %.4f               %.4f\n", median(o_mean), median(m_mean));
    std::printf("  best window (floor) %.4f               %.4f\n", median(o_win), median(m_win));
    std::printf("  InverseMap default  %.4f               %.4f\n", median(o_inv), median(m_inv));
    return 0;
}
