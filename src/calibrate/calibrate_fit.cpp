#include "calibrate/calibrate_fit.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Dense>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/color_matcher.h"
#include "report/spectral_metrics.h"

namespace skinspace {
namespace {

// Bounded coordinates: x = lo + (hi - lo) sigmoid(z), or in ln x for log-scaled quantities.
struct Bound {
    double lo, hi;
    bool log;
    double to_x(double z) const {
        const double s = 1 / (1 + std::exp(-z));
        return log ? std::exp(std::log(lo) + (std::log(hi) - std::log(lo)) * s) : lo + (hi - lo) * s;
    }
    double to_z(double x) const {
        // Starting values on (or beyond) a bound are moved just inside it.
        double s = log ? (std::log(x) - std::log(lo)) / (std::log(hi) - std::log(lo)) : (x - lo) / (hi - lo);
        s = std::clamp(s, 1e-4, 1 - 1e-4);
        return std::log(s / (1 - s));
    }
};

std::array<Bound, kSpectrumParams> param_bounds(const ModelConfig& c) {
    return {{{c.melanin.min, c.melanin.max, true},
             {c.eumelanin_ratio.min, c.eumelanin_ratio.max, false},
             {c.blood.min, c.blood.max, true},
             {c.oxygenation.min, c.oxygenation.max, false},
             {c.thickness_um.min, c.thickness_um.max, false},
             {kOcclusionMin, 1.0, false}}};
}

Bound constant_bound(int j) { return {kConstantSpecs[size_t(j)].min, kConstantSpecs[size_t(j)].max, false}; }

constexpr double kDiffStep = 1e-5;  // forward-difference step in z (sigmoid coordinates, O(1) scale)
constexpr double kRidge = 1e-9;     // keeps the normal matrix definite for unidentified directions

// The problem: unknowns z = [free constants..., spectrum 0 (6), spectrum 1 (6), ...].
struct Problem {
    const CalibrationModel& model;
    const FitSpectra& data;
    std::vector<int> free_constants;
    Constants fixed;
    std::array<Bound, kSpectrumParams> pb;

    size_t unknowns() const { return free_constants.size() + kSpectrumParams * data.size(); }
    Constants constants(const Eigen::VectorXd& z) const {
        Constants k = fixed;
        for (size_t j = 0; j < free_constants.size(); ++j)
            k[size_t(free_constants[j])] = constant_bound(free_constants[j]).to_x(z(Eigen::Index(j)));
        return k;
    }
    SpectrumParams params(const Eigen::VectorXd& z, size_t s) const {
        SpectrumParams p;
        const size_t off = free_constants.size() + kSpectrumParams * s;
        for (size_t i = 0; i < size_t(kSpectrumParams); ++i) p[i] = pb[i].to_x(z(Eigen::Index(off + i)));
        return p;
    }
    // Residuals of spectrum s (every fit wavelength; unusable ones 0).
    void residual(const SpectrumParams& p, const Constants& k, size_t s, double* out) const {
        model.spectrum(p, k, out);
        const std::vector<double>& m = data.values[s];
        for (size_t i = 0; i < m.size(); ++i) out[i] = std::isnan(m[i]) ? 0.0 : out[i] - m[i];
    }
};

double sum_sq(const Eigen::VectorXd& r) { return r.squaredNorm(); }

// LM over the whole problem. z: start, updated in place. Returns the final cost.
double levenberg_marquardt(const Problem& P, Eigen::VectorXd& z, const CalibrationFitOptions& o, int* iterations) {
    const size_t S = P.data.size(), W = P.model.wavelengths_nm().size(), G = P.free_constants.size();
    const size_t N = P.unknowns();
    auto residuals = [&](const Eigen::VectorXd& zz, Eigen::VectorXd& r) {
        r.resize(Eigen::Index(S * W));
        const Constants k = P.constants(zz);
        for (size_t s = 0; s < S; ++s) P.residual(P.params(zz, s), k, s, r.data() + s * W);
    };
    Eigen::VectorXd r, r_try;
    residuals(z, r);
    double cost = sum_sq(r), lambda = 1e-3;
    int it = 0;
    std::vector<double> buf(W);
    for (; it < o.max_iterations; ++it) {
        // Jacobian: global columns touch every residual, spectrum columns their own block.
        Eigen::MatrixXd Jg(Eigen::Index(S * W), Eigen::Index(G));
        const Constants k = P.constants(z);
        for (size_t j = 0; j < G; ++j) {
            Eigen::VectorXd zz = z;
            zz(Eigen::Index(j)) += kDiffStep;
            const Constants kj = P.constants(zz);
            for (size_t s = 0; s < S; ++s) {
                P.residual(P.params(z, s), kj, s, buf.data());
                for (size_t i = 0; i < W; ++i)
                    Jg(Eigen::Index(s * W + i), Eigen::Index(j)) = (buf[i] - r(Eigen::Index(s * W + i))) / kDiffStep;
            }
        }
        std::vector<Eigen::MatrixXd> Js(S, Eigen::MatrixXd(Eigen::Index(W), kSpectrumParams));
        for (size_t s = 0; s < S; ++s) {
            const size_t off = G + kSpectrumParams * s;
            for (int q = 0; q < kSpectrumParams; ++q) {
                Eigen::VectorXd zz = z;
                zz(Eigen::Index(off + size_t(q))) += kDiffStep;
                P.residual(P.params(zz, s), k, s, buf.data());
                for (size_t i = 0; i < W; ++i) Js[s](Eigen::Index(i), q) = (buf[i] - r(Eigen::Index(s * W + i))) / kDiffStep;
            }
        }
        // Normal equations, dense (N = G + 6 S is a few hundred).
        Eigen::MatrixXd A = Eigen::MatrixXd::Zero(Eigen::Index(N), Eigen::Index(N));
        Eigen::VectorXd g = Eigen::VectorXd::Zero(Eigen::Index(N));
        if (G > 0) {
            A.topLeftCorner(Eigen::Index(G), Eigen::Index(G)) = Jg.transpose() * Jg;
            g.head(Eigen::Index(G)) = Jg.transpose() * r;
        }
        for (size_t s = 0; s < S; ++s) {
            const Eigen::Index off = Eigen::Index(G + kSpectrumParams * s);
            const auto rs = r.segment(Eigen::Index(s * W), Eigen::Index(W));
            A.block(off, off, kSpectrumParams, kSpectrumParams) = Js[s].transpose() * Js[s];
            g.segment(off, kSpectrumParams) = Js[s].transpose() * rs;
            if (G > 0) {
                const Eigen::MatrixXd c = Jg.middleRows(Eigen::Index(s * W), Eigen::Index(W)).transpose() * Js[s];
                A.block(0, off, Eigen::Index(G), kSpectrumParams) = c;
                A.block(off, 0, kSpectrumParams, Eigen::Index(G)) = c.transpose();
            }
        }
        bool improved = false;
        for (int tries = 0; tries < 12 && !improved; ++tries) {
            Eigen::MatrixXd D = A;
            for (Eigen::Index i = 0; i < Eigen::Index(N); ++i) D(i, i) += lambda * (A(i, i) + kRidge) + kRidge;
            const Eigen::VectorXd step = -D.ldlt().solve(g);
            Eigen::VectorXd zt = z + step;
            residuals(zt, r_try);
            const double c = sum_sq(r_try);
            if (std::isfinite(c) && c < cost) {
                const double drop = (cost - c) / std::max(cost, 1e-300);
                z = zt;
                r = r_try;
                cost = c;
                lambda = std::max(lambda * 0.3, 1e-9);
                improved = true;
                if (drop < o.relative_tolerance) {
                    if (iterations) *iterations = it + 1;
                    return cost;
                }
            } else {
                lambda *= 10;
            }
        }
        if (!improved) break;
    }
    if (iterations) *iterations = it;
    return cost;
}

Problem make_problem(const CalibrationModel& model, const FitSpectra& data, const Constants& start,
                     const std::array<bool, kConstantCount>& free) {
    Problem P{model, data, {}, start, param_bounds(model.base())};
    for (int j = 0; j < kConstantCount; ++j)
        if (free[size_t(j)]) P.free_constants.push_back(j);
    return P;
}

void put_params(const Problem& P, Eigen::VectorXd& z, size_t s, const SpectrumParams& p) {
    const size_t off = P.free_constants.size() + kSpectrumParams * s;
    for (size_t i = 0; i < size_t(kSpectrumParams); ++i) z(Eigen::Index(off + i)) = P.pb[i].to_z(p[i]);
}

// Per-spectrum fits from the 3 x 2 start grid, best kept.
std::vector<SpectrumParams> start_params(const CalibrationModel& model, const FitSpectra& data, const Constants& k) {
    std::vector<SpectrumParams> out(data.size());
    CalibrationFitOptions o;
    o.free.fill(false);
    o.max_iterations = 40;
    for (size_t s = 0; s < data.size(); ++s) {
        FitSpectra one = subset(data, {s});
        const Problem P = make_problem(model, one, k, o.free);
        double best = INFINITY;
        for (double vm : {0.005, 0.02, 0.08, 0.3})
            for (double vb : {0.003, 0.01, 0.04})
                for (double t : {50.0, 150.0}) {
                    Eigen::VectorXd z(kSpectrumParams);
                    put_params(P, z, 0, {vm, 0.7, vb, 0.75, t, 0.95});
                    const double c = levenberg_marquardt(P, z, o, nullptr);
                    if (c < best) {
                        best = c;
                        out[s] = P.params(z, 0);
                    }
                }
    }
    return out;
}

double interp_measured(const MeasuredSpectra& m, size_t s, double l) {
    const std::vector<double>& w = m.wavelength_nm;
    if (l < w.front() || l > w.back()) return NAN;
    const size_t hi = size_t(std::lower_bound(w.begin(), w.end(), l) - w.begin());
    if (w[hi] == l) return m.measured[s][hi] ? m.values[s][hi] : NAN;
    const size_t lo = hi - 1;
    if (!m.measured[s][lo] || !m.measured[s][hi]) return NAN;
    const double t = (l - w[lo]) / (w[hi] - w[lo]);
    return (1 - t) * m.values[s][lo] + t * m.values[s][hi];
}

}  // namespace

FitSpectra prepare_spectra(const MeasuredSpectra& m, const std::vector<double>& wl, size_t min_bands) {
    FitSpectra out;
    for (size_t s = 0; s < m.size(); ++s) {
        std::vector<double> v(wl.size());
        size_t usable = 0;
        for (size_t i = 0; i < wl.size(); ++i) {
            v[i] = interp_measured(m, s, wl[i]);
            usable += !std::isnan(v[i]);
        }
        if (usable < min_bands) {
            std::ostringstream msg;
            msg << m.path << ": spectrum '" << m.names[s] << "' has " << usable
                << " usable bands at the fit wavelengths " << wl.front() << "-" << wl.back() << " nm (need at least "
                << min_bands << "); measure it over more of that range or leave it out";
            throw std::invalid_argument(msg.str());
        }
        out.names.push_back(m.names[s]);
        out.values.push_back(std::move(v));
    }
    return out;
}

FitSpectra concat(const std::vector<FitSpectra>& sets) {
    FitSpectra out;
    for (const FitSpectra& s : sets) {
        out.names.insert(out.names.end(), s.names.begin(), s.names.end());
        out.values.insert(out.values.end(), s.values.begin(), s.values.end());
    }
    return out;
}

FitSpectra subset(const FitSpectra& s, const std::vector<size_t>& index) {
    FitSpectra out;
    for (size_t i : index) {
        out.names.push_back(s.names[i]);
        out.values.push_back(s.values[i]);
    }
    return out;
}

CalibrationFit fit_joint(const CalibrationModel& model, const FitSpectra& data, const Constants& start,
                    const CalibrationFitOptions& o, const std::vector<SpectrumParams>* warm) {
    auto run = [&](const Constants& k0, const std::vector<SpectrumParams>& p0) {
        const Problem P = make_problem(model, data, k0, o.free);
        Eigen::VectorXd z(Eigen::Index(P.unknowns()));
        for (size_t j = 0; j < P.free_constants.size(); ++j)
            z(Eigen::Index(j)) = constant_bound(P.free_constants[j]).to_z(k0[size_t(P.free_constants[j])]);
        for (size_t s = 0; s < data.size(); ++s) put_params(P, z, s, p0[s]);
        CalibrationFit r;
        r.cost = levenberg_marquardt(P, z, o, &r.iterations);
        r.constants = P.constants(z);
        for (size_t s = 0; s < data.size(); ++s) r.params.push_back(P.params(z, s));
        return r;
    };
    if (warm) return run(start, *warm);
    CalibrationFit r = run(start, start_params(model, data, start));
    const bool any_free = std::find(o.free.begin(), o.free.end(), true) != o.free.end();
    if (!any_free) return r;
    // Second round: a spectrum whose start was chosen at the starting constants may sit in a
    // local minimum under the fitted ones; restart each from the grid at the fitted constants,
    // keep whichever start fits it better, and refit jointly.
    const std::vector<SpectrumParams> fresh = start_params(model, data, r.constants);
    std::vector<SpectrumParams> p1 = r.params;
    std::vector<double> a(model.wavelengths_nm().size()), b(a.size());
    for (size_t s = 0; s < data.size(); ++s) {
        model.spectrum(r.params[s], r.constants, a.data());
        model.spectrum(fresh[s], r.constants, b.data());
        double ca = 0, cb = 0;
        for (size_t i = 0; i < a.size(); ++i)
            if (!std::isnan(data.values[s][i])) {
                ca += std::pow(a[i] - data.values[s][i], 2);
                cb += std::pow(b[i] - data.values[s][i], 2);
            }
        if (cb < ca) p1[s] = fresh[s];
    }
    const CalibrationFit r2 = run(r.constants, p1);
    return r2.cost <= r.cost ? r2 : r;
}

std::vector<SpectrumParams> fit_spectra(const CalibrationModel& model, const FitSpectra& data, const Constants& k) {
    CalibrationFitOptions o;
    o.free.fill(false);
    return fit_joint(model, data, k, o).params;
}

std::vector<CalibrationFigures> fit_figures(const CalibrationModel& model, const FitSpectra& data, const Constants& k,
                                    const std::vector<SpectrumParams>& p) {
    const std::vector<double>& wl = model.wavelengths_nm();
    std::vector<CalibrationFigures> out(data.size());
    for (size_t s = 0; s < data.size(); ++s) {
        const std::vector<double> r = model.spectrum(p[s], k);
        std::vector<double> sq, nir, red, use_wl, use_m, use_r;
        for (size_t i = 0; i < wl.size(); ++i) {
            const double m = data.values[s][i];
            if (std::isnan(m)) continue;
            use_wl.push_back(wl[i]);
            use_m.push_back(m);
            use_r.push_back(r[i]);
            if (wl[i] >= 400 && wl[i] <= 700) sq.push_back((r[i] - m) * (r[i] - m));
            if (m > 0 && wl[i] >= 850 && wl[i] <= 950) nir.push_back(r[i] / m);
            if (m > 0 && wl[i] >= 750 && wl[i] <= 850) red.push_back(r[i] / m);
        }
        double mean_sq = 0;
        for (double v : sq) mean_sq += v / double(sq.size());
        out[s].rms_400_700 = sq.empty() ? NAN : std::sqrt(mean_sq);
        out[s].nir_850_950 = quantile(nir, 0.5);
        out[s].nir_750_850 = quantile(red, 0.5);
        const ColorMatcher a(use_wl, "A", "2");
        out[s].de00_a = ciede2000(xyz_to_lab(a.xyz(use_m), a.white_xyz()), xyz_to_lab(a.xyz(use_r), a.white_xyz()));
    }
    return out;
}

Bootstrap bootstrap_constants(const CalibrationModel& model, const FitSpectra& data, const CalibrationFit& full,
                              int resamples, uint64_t seed, const CalibrationFitOptions& o) {
    Bootstrap b;
    uint64_t state = seed;
    auto next = [&] {  // splitmix64: the same sequence on every platform
        uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    };
    const size_t S = data.size();
    for (int r = 0; r < resamples; ++r) {
        std::vector<size_t> idx(S);
        std::vector<SpectrumParams> warm(S);
        for (size_t s = 0; s < S; ++s) {
            idx[s] = size_t(next() % S);
            warm[s] = full.params[idx[s]];
        }
        b.samples.push_back(fit_joint(model, subset(data, idx), full.constants, o, &warm).constants);
    }
    for (int j = 0; j < kConstantCount; ++j) {
        double mean = 0, var = 0;
        for (const Constants& c : b.samples) mean += c[size_t(j)] / double(b.samples.size());
        for (const Constants& c : b.samples) var += std::pow(c[size_t(j)] - mean, 2);
        b.sd[size_t(j)] = b.samples.size() > 1 ? std::sqrt(var / double(b.samples.size() - 1)) : NAN;
    }
    return b;
}

}  // namespace skinspace
