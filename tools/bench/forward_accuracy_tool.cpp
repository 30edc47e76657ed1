// forward_accuracy_tool: the forward map against independent Monte Carlo truth at random
// off-grid tones (issue 4 acceptance: dE00 median <= 0.1, p99 <= 0.5; spectral RMS median
// <= 0.002).
//
// usage: forward_accuracy_tool [TABLE=lut/default.h5] [--typical N=2000] [--full N=500]
//                              [--walks W=table's] [--seed S=table's+7919] [--thicknesses K=24]
//
// Truth: the white Monte Carlo estimator of the bake and of simulate_tone (trace_white +
// reweighting), with the table's model config, walk count and exit boundary, and a different
// seed, so truth and table noise are independent. To make 2500 tones affordable, the tones of
// one set share the walks of each wavelength: their thicknesses are drawn from K random
// off-grid values (tallied in one trace), the other four parameters are continuous. Tones are
// then correlated through the shared walks, but each is an unbiased estimate with the same
// variance as simulate_tone's. The MC noise floor is reported: the median dE00 / spectral RMS
// between the truth and the truth perturbed by its own standard error (the table at the same
// walk count carries about the same noise, so sqrt(2) x that floor is what a perfect
// interpolator would score).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "config/model_config.h"
#include "core/paths.h"
#include "forward/forward_map.h"
#include "mc/white.h"
#include "physics/skin_optics.h"
#include "bake/path_reweight.h"
#include "table/table_io.h"

using namespace skinspace;

namespace {

struct ToneSet {
    std::string name;
    std::vector<SkinParams> tones;
    std::vector<double> thickness_um;   // K sorted values
    std::vector<size_t> thickness_of;   // per tone, index into thickness_um
};

ToneSet draw(const std::string& name, size_t n, const std::array<double, 5>& lo,
             const std::array<double, 5>& hi, const Grid& grid, size_t k, std::mt19937_64& rng) {
    ToneSet s;
    s.name = name;
    // Uniform in the warped coordinate (how the table spends its nodes), inside [lo, hi].
    auto sample = [&](int d) {
        const Axis& a = grid.axes[d];
        std::uniform_real_distribution<double> U(warp_forward(a.warp, lo[d]), warp_forward(a.warp, hi[d]));
        return warp_inverse(a.warp, U(rng));
    };
    for (size_t i = 0; i < k; ++i) s.thickness_um.push_back(sample(4));
    std::sort(s.thickness_um.begin(), s.thickness_um.end());
    std::uniform_int_distribution<size_t> K(0, k - 1);
    for (size_t i = 0; i < n; ++i) {
        SkinParams p;
        p.melanin = sample(0);
        p.eumelanin_ratio = sample(1);
        p.blood = sample(2);
        p.oxygenation = sample(3);
        s.thickness_of.push_back(K(rng));
        p.thickness_um = s.thickness_um[s.thickness_of.back()];
        s.tones.push_back(p);
    }
    return s;
}

// truth[i * W + l], stderr likewise.
void simulate(const ToneSet& s, const SkinOptics& optics, const std::vector<double>& wl,
              uint64_t walks, uint64_t seed, std::vector<double>& truth, std::vector<double>& se) {
    size_t n = s.tones.size(), W = wl.size(), K = s.thickness_um.size();
    truth.assign(n * W, 0);
    se.assign(n * W, 0);
    std::vector<double> t_cm;
    for (double t : s.thickness_um) t_cm.push_back(t * 1e-4);
    for (size_t l = 0; l < W; ++l) {
        mc::Medium m;
        m.mu_s_per_cm = optics.mu_s_per_cm(wl[l]);
        m.g = optics.g(wl[l]);
        m.n_inside = optics.config().refractive_index;
        m.boundary = optics.config().exit == ExitBoundary::Fresnel ? mc::Boundary::Fresnel
                                                                   : mc::Boundary::IndexMatched;
        std::vector<double> ae(n), ad(n);
        double mu_min = INFINITY;
        for (size_t i = 0; i < n; ++i) {
            ae[i] = optics.mu_a_epidermis_per_cm(s.tones[i], wl[l]);
            ad[i] = optics.mu_a_dermis_per_cm(s.tones[i], wl[l]);
            mu_min = std::min({mu_min, ae[i], ad[i]});
        }
        uint64_t stream = uint64_t(std::llround(wl[l] * 1000.0));
        mc::WhiteWalks w = mc::trace_white(m, t_cm, mu_min, walks, seed, stream);
        for (size_t k = 0; k < K; ++k) {
            std::vector<size_t> members;
            std::vector<double> a, b;
            for (size_t i = 0; i < n; ++i)
                if (s.thickness_of[i] == k) {
                    members.push_back(i);
                    a.push_back(ae[i]);
                    b.push_back(ad[i]);
                }
            if (members.empty()) continue;
            ExitedWalks view;
            view.launched = w.walks_launched;
            view.weight = w.weight.data();
            view.path_total_cm = w.path_total_cm.data();
            view.path_epi_cm = w.path_epi_cm.data() + k;
            view.stride = K;
            view.count = w.reflected_count();
            ReweightResult r = reweight_grid(view, a, b);
            for (size_t j = 0; j < members.size(); ++j) {
                truth[members[j] * W + l] = r.reflectance(j, j);
                se[members[j] * W + l] = r.stderr_(j, j);
            }
        }
        if ((l + 1) % 25 == 0 || l + 1 == W)
            std::fprintf(stderr, "  %s: truth %zu/%zu wavelengths\n", s.name.c_str(), l + 1, W);
    }
}

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    double pos = q * (v.size() - 1);
    size_t i = size_t(pos);
    double f = pos - i;
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

}  // namespace

int main(int argc, char** argv) try {
    std::string path = default_table_path();
    size_t n_typical = 2000, n_full = 500, kThick = 24;
    uint64_t walks = 0, seed = 0;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
            return argv[++i];
        };
        if (a == "--typical") n_typical = std::stoul(next());
        else if (a == "--full") n_full = std::stoul(next());
        else if (a == "--walks") walks = std::stoull(next());
        else if (a == "--seed") seed = std::stoull(next());
        else if (a == "--thicknesses") kThick = std::stoul(next());
        else if (!a.empty() && a[0] == '-') throw std::invalid_argument("unknown option " + a);
        else path = a;
    }
    auto table = std::make_shared<const SkinTable>(read_table(path, TableReadOptions{false}));
    const SkinTable& t = *table;
    if (walks == 0) walks = t.provenance.walks_per_wavelength;
    if (seed == 0) seed = t.provenance.seed + 7919;
    if (seed == t.provenance.seed) throw std::invalid_argument("--seed equals the table's seed: truth would not be independent");
    SkinOptics optics(parse_model_config(t.provenance.model_toml, path + ":model_toml", config_dir()));
    std::printf("table %s: %zu nodes, %zu wavelengths, %d PCA components, %llu walks, seed %llu\n",
                path.c_str(), t.nodes(), t.wavelengths(), t.pca_components,
                (unsigned long long)t.provenance.walks_per_wavelength,
                (unsigned long long)t.provenance.seed);
    std::printf("truth: white MC, %llu walks per wavelength, seed %llu, %zu thicknesses per set\n",
                (unsigned long long)walks, (unsigned long long)seed, kThick);

    ForwardMap f_log(table, ColorInterpolation::log_xyz), f_lin(table, ColorInterpolation::xyz);
    ColorMatcher matcher(t.wavelengths_nm, "D65", "2");
    const Grid& g = t.grid;
    std::array<double, 5> full_lo, full_hi;
    for (int d = 0; d < 5; ++d) {
        full_lo[d] = g.axes[d].min;
        full_hi[d] = g.axes[d].max;
    }
    // MODEL.md typical healthy skin, clipped to the table's ranges.
    ParamArray typ_lo = kTypicalSkinMin, typ_hi = kTypicalSkinMax;
    for (int d = 0; d < 5; ++d) {
        typ_lo[d] = std::max(typ_lo[d], full_lo[d]);
        typ_hi[d] = std::min(typ_hi[d], full_hi[d]);
    }
    std::mt19937_64 rng(seed);
    std::vector<ToneSet> sets;
    if (n_typical) sets.push_back(draw("typical", n_typical, typ_lo, typ_hi, g, kThick, rng));
    if (n_full) sets.push_back(draw("full", n_full, full_lo, full_hi, g, kThick, rng));

    size_t W = t.wavelengths();
    bool all_pass = true;
    for (const ToneSet& s : sets) {
        std::vector<double> truth, se;
        simulate(s, optics, t.wavelengths_nm, walks, seed, truth, se);
        std::vector<double> de_log, de_lin, de_spec, rms, noise_de, noise_rms, se_all;
        std::normal_distribution<double> N01;
        std::mt19937_64 nrng(seed + 1);
        for (size_t i = 0; i < s.tones.size(); ++i) {
            const double* tr = &truth[i * W];
            Eigen::Vector3d lab_truth = xyz_to_lab(matcher.xyz(tr, W), matcher.white_xyz());
            de_log.push_back(ciede2000(f_log.color(s.tones[i]).lab, lab_truth));
            de_lin.push_back(ciede2000(f_lin.color(s.tones[i]).lab, lab_truth));
            std::vector<double> sp = f_log.spectrum(s.tones[i]), noisy(W);
            de_spec.push_back(ciede2000(xyz_to_lab(matcher.xyz(sp), matcher.white_xyz()), lab_truth));
            double sum = 0, nsum = 0;
            for (size_t l = 0; l < W; ++l) {
                sum += (sp[l] - tr[l]) * (sp[l] - tr[l]);
                double e = se[i * W + l] * N01(nrng);
                noisy[l] = tr[l] + e;
                nsum += e * e;
                se_all.push_back(se[i * W + l]);
            }
            rms.push_back(std::sqrt(sum / W));
            noise_rms.push_back(std::sqrt(nsum / W));
            noise_de.push_back(ciede2000(xyz_to_lab(matcher.xyz(noisy), matcher.white_xyz()), lab_truth));
        }
        double med = quantile(de_log, 0.5), p99 = quantile(de_log, 0.99), rmed = quantile(rms, 0.5);
        std::printf("\n[%s] %zu tones\n", s.name.c_str(), s.tones.size());
        std::printf("  dE00 interpolated ln XYZ : median %.4f  p99 %.4f  max %.4f\n", med, p99, quantile(de_log, 1));
        std::printf("  dE00 interpolated XYZ    : median %.4f  p99 %.4f  max %.4f\n", quantile(de_lin, 0.5),
                    quantile(de_lin, 0.99), quantile(de_lin, 1));
        std::printf("  dE00 from the spectrum   : median %.4f  p99 %.4f\n", quantile(de_spec, 0.5), quantile(de_spec, 0.99));
        std::printf("  spectral RMS             : median %.5f  p99 %.5f\n", rmed, quantile(rms, 0.99));
        std::printf("  MC noise of truth        : stderr(R) median %.2e; noise-only dE00 median %.4f p99 %.4f, "
                    "RMS median %.5f\n",
                    quantile(se_all, 0.5), quantile(noise_de, 0.5), quantile(noise_de, 0.99), quantile(noise_rms, 0.5));
        bool pass = med <= 0.1 && p99 <= 0.5 && rmed <= 0.002;
        std::printf("  targets (median <= 0.1, p99 <= 0.5, RMS median <= 0.002): %s\n", pass ? "PASS" : "FAIL");
        all_pass = all_pass && pass;
    }
    return all_pass ? 0 : 2;
} catch (const std::exception& e) {
    std::fprintf(stderr, "forward_accuracy_tool: error: %s\n", e.what());
    return 1;
}
