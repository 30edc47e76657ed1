#include "report/similarity_report.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "report/measured_baseline.h"
#include "report/spectral_metrics.h"

namespace skinspace {
namespace {

using nlohmann::json;

json params_json(const SkinParams& p) {
    return json::array({p.melanin, p.eumelanin_ratio, p.blood, p.oxygenation, p.thickness_um});
}

json stats(const std::vector<double>& v) { return distribution_summary(v); }

json metrics_columns(const std::vector<SpectralMetrics>& m) {
    std::vector<double> rms, gfc, angle;
    for (const SpectralMetrics& x : m) {
        rms.push_back(x.rms);
        gfc.push_back(x.gfc);
        angle.push_back(x.angle_deg);
    }
    return {{"rms", rms}, {"gfc", gfc}, {"angle_deg", angle}};
}

// NIR band ratios of one model spectrum per measured spectrum (measured_baseline.h).
json nir_columns(const MeasuredSpectra& m, const std::vector<std::vector<double>>& model_at,
                 const std::vector<std::vector<bool>>& use) {
    std::vector<double> nir(m.size()), red(m.size());
    for (size_t s = 0; s < m.size(); ++s) {
        nir[s] = band_ratio(m.wavelength_nm, m.values[s], model_at[s], use[s], kNirBandLoNm, kNirBandHiNm);
        red[s] = band_ratio(m.wavelength_nm, m.values[s], model_at[s], use[s], kRedEdgeLoNm, kRedEdgeHiNm);
    }
    return {{"nir_850_950", nir}, {"nir_750_850", red}};
}

// The baseline of set k: the mean of every other set of the report; with one set only, the
// mean of the set's other spectra (leave-one-out), recomputed per spectrum.
struct Baseline {
    std::vector<std::vector<double>> spectra;  // per target, table grid, scaled to its Y
    std::string fit_on;
};

Baseline baseline_for(const std::vector<MeasuredSet>& sets, size_t k, const std::vector<double>& grid_nm,
                      const Eigen::MatrixX3d& target_xyz_d65) {
    Baseline b;
    const MeasuredSpectra& m = sets[k].spectra;
    auto scaled = [&](const MeanSpectrum& mean, size_t s) {
        const double y = mean_spectrum_y_d65(mean), f = target_xyz_d65(Eigen::Index(s), 1) / y;
        std::vector<double> r(mean.reflectance);
        for (double& v : r) v *= f;
        return r;
    };
    if (sets.size() > 1) {
        std::vector<const MeasuredSpectra*> others;
        std::vector<std::string> labels;
        for (size_t j = 0; j < sets.size(); ++j)
            if (j != k) {
                others.push_back(&sets[j].spectra);
                labels.push_back(sets[j].label);
            }
        const MeanSpectrum mean = mean_measured_spectrum(others, labels, grid_nm);
        for (size_t s = 0; s < m.size(); ++s) b.spectra.push_back(scaled(mean, s));
        b.fit_on = "mean of the other sets (";
        for (size_t j = 0; j < labels.size(); ++j) b.fit_on += (j ? ", " : "") + labels[j];
        b.fit_on += "), " + std::to_string(mean.spectra) + " spectra";
    } else {
        for (size_t s = 0; s < m.size(); ++s) {
            if (m.size() < 2) {
                b.spectra.push_back(std::vector<double>(grid_nm.size(), NAN));
                continue;
            }
            const MeanSpectrum mean = mean_measured_spectrum({&m}, {sets[k].label}, grid_nm, {{0, s}});
            b.spectra.push_back(scaled(mean, s));
        }
        b.fit_on = "leave-one-out mean of the same set (only one set given)";
    }
    return b;
}

json metrics_summary(const json& columns) {
    json s;
    for (const char* k : {"rms", "gfc", "angle_deg", "nir_850_950", "nir_750_850"})
        if (columns.contains(k)) s[k] = stats(columns[k].get<std::vector<double>>());
    return s;
}

}  // namespace

SkinParams node_params(const Grid& grid, size_t node) {
    std::array<double, kParamCount> v{};
    for (int a = kParamCount - 1; a >= 0; --a) {
        const Axis& ax = grid.axes[size_t(a)];
        const size_t k = node % size_t(ax.nodes);
        node /= size_t(ax.nodes);
        const double t = double(k) / double(ax.nodes - 1);
        v[size_t(a)] = warp_inverse(ax.warp, ax.u_min() + t * (ax.u_max() - ax.u_min()));
    }
    return array_to_params(v);
}

std::vector<size_t> closest_nodes(const SkinTable& table, const MeasuredSpectra& m,
                                  const std::vector<std::vector<bool>>& use, size_t block_nodes) {
    const double t_lo = table.wavelengths_nm.front(), t_hi = table.wavelengths_nm.back();
    std::vector<size_t> bands;  // indices into m's grid inside the table range
    std::vector<double> at_nm;
    for (size_t i = 0; i < m.wavelength_nm.size(); ++i)
        if (m.wavelength_nm[i] >= t_lo && m.wavelength_nm[i] <= t_hi) {
            bands.push_back(i);
            at_nm.push_back(m.wavelength_nm[i]);
        }
    const size_t S = m.size(), B = bands.size(), W = table.wavelengths();
    std::vector<size_t> best(S, 0);
    if (B == 0 || S == 0) return best;
    const LinearResampler resample(table.wavelengths_nm, at_nm);
    // Masked squared distance d(n, s) = sum_b k_sb (t_nb - m_sb)^2
    //   = (T.^2 K^T)(n, s) - 2 (T (K.*M)^T)(n, s) + sum_b k_sb m_sb^2; the last term is the
    // same for every node, so the ranking leaves it out.
    Eigen::MatrixXf K(S, B), KM(S, B);
    for (size_t s = 0; s < S; ++s)
        for (size_t b = 0; b < B; ++b) {
            const float k = use[s][bands[b]] ? 1.0f : 0.0f, v = float(m.values[s][bands[b]]);
            K(Eigen::Index(s), Eigen::Index(b)) = k;
            KM(Eigen::Index(s), Eigen::Index(b)) = k * v;
        }
    // The float expansion cancels (sum m^2 ~ 1 against differences ~1e-7), so it only
    // shortlists: the kCandidates smallest per spectrum are re-ranked exactly in double.
    constexpr size_t kCandidates = 16;
    using Candidate = std::pair<float, size_t>;  // (approximate distance, node), max-heap
    std::vector<std::vector<Candidate>> heap(S);
    Eigen::MatrixXf T;
    std::vector<float> row(B);
    for_each_node_block(table, block_nodes, [&](size_t first, size_t n, const float* spectra) {
        T.resize(Eigen::Index(n), Eigen::Index(B));
        for (size_t r = 0; r < n; ++r) {
            resample.apply(spectra + r * W, row.data());
            for (size_t b = 0; b < B; ++b) T(Eigen::Index(r), Eigen::Index(b)) = row[b];
        }
        const Eigen::MatrixXf D =
            T.array().square().matrix() * K.transpose() - 2.0f * (T * KM.transpose());
#pragma omp parallel for schedule(static)
        for (long long ss = 0; ss < (long long)S; ++ss) {
            const size_t s = size_t(ss);
            std::vector<Candidate>& h = heap[s];
            for (size_t r = 0; r < n; ++r) {
                const float d = D(Eigen::Index(r), Eigen::Index(s));
                if (h.size() < kCandidates) {
                    h.emplace_back(d, first + r);
                    std::push_heap(h.begin(), h.end());
                } else if (d < h.front().first) {
                    std::pop_heap(h.begin(), h.end());
                    h.back() = {d, first + r};
                    std::push_heap(h.begin(), h.end());
                }
            }
        }
    });
#pragma omp parallel for schedule(dynamic, 4)
    for (long long ss = 0; ss < (long long)S; ++ss) {
        const size_t s = size_t(ss);
        std::vector<float> spec(W);
        std::vector<double> at(B);
        double best_d = INFINITY;
        for (const Candidate& c : heap[s]) {
            table.spectrum(c.second, spec.data());
            resample.apply(spec.data(), at.data());
            double d = 0;
            for (size_t b = 0; b < B; ++b) {
                if (!use[s][bands[b]]) continue;
                const double e = double(at[b]) - m.values[s][bands[b]];
                d += e * e;
            }
            if (d < best_d || (d == best_d && c.second < best[s])) {
                best_d = d;
                best[s] = c.second;
            }
        }
    }
    return best;
}

json similarity_report(const ReportTable& t, const InverseMap& inverse, const std::vector<MeasuredSet>& sets,
                       const SimilarityOptions& o) {
    const SkinTable& table = *t.table;
    const double t_lo = table.wavelengths_nm.front(), t_hi = table.wavelengths_nm.back();
    const double vis_hi = std::min(780.0, t_hi);
    const size_t W = table.wavelengths();
    json out;
    out["kind"] = "similarity";
    out["table"] = {{"path", t.path}, {"nodes", table.nodes()}, {"wavelength_nm", table.wavelengths_nm}};
    out["ranges_nm"] = {{"vis", {t_lo, vis_hi}}, {"full", {t_lo, t_hi}}};
    out["sets"] = json::array();
    for (size_t set_index = 0; set_index < sets.size(); ++set_index) {
        const MeasuredSet& set = sets[set_index];
        const MeasuredSpectra& m = set.spectra;
        const size_t S = m.size();
        std::vector<std::vector<bool>> use_full(S), use_vis(S);
        for (size_t s = 0; s < S; ++s) {
            use_full[s] = measured_bands(m, s, t_lo, t_hi);
            use_vis[s] = measured_bands(m, s, t_lo, vis_hi);
        }
        const std::vector<size_t> closest = closest_nodes(table, m, use_full, o.block_nodes);
        const RecoveredSet rec = recover_spectra(inverse, m);

        // Both model spectra of every measured one, on the measured grid (clamped into the
        // table range; out-of-range bands are masked out anyway).
        std::vector<double> at_nm(m.wavelength_nm);
        for (double& w : at_nm) w = std::clamp(w, t_lo, t_hi);
        const LinearResampler resample(table.wavelengths_nm, at_nm);
        const Baseline base = baseline_for(sets, set_index, table.wavelengths_nm, rec.xyz_d65);
        std::vector<SpectralMetrics> c_vis(S), c_full(S), r_vis(S), r_full(S), b_vis(S), b_full(S);
        std::vector<std::vector<double>> c_on_m(S), r_on_m(S), b_on_m(S);
        std::vector<std::vector<double>> c_spec(S), r_spec(S);
        json c_params = json::array(), r_params = json::array();
        std::vector<double> occlusion(S), residual(S);
        std::vector<bool> in_gamut(S);
        for (size_t s = 0; s < S; ++s) {
            std::vector<float> node_spec(W);
            table.spectrum(closest[s], node_spec.data());
            c_spec[s].assign(node_spec.begin(), node_spec.end());
            r_spec[s].resize(W);
            for (size_t i = 0; i < W; ++i) r_spec[s][i] = rec.spectra(Eigen::Index(s), Eigen::Index(i));
            const std::vector<double> c_at = resample.apply(c_spec[s]), r_at = resample.apply(r_spec[s]);
            c_vis[s] = spectral_metrics(m.values[s], c_at, use_vis[s]);
            c_full[s] = spectral_metrics(m.values[s], c_at, use_full[s]);
            r_vis[s] = spectral_metrics(m.values[s], r_at, use_vis[s]);
            r_full[s] = spectral_metrics(m.values[s], r_at, use_full[s]);
            const std::vector<double> b_at = resample.apply(base.spectra[s]);
            b_vis[s] = spectral_metrics(m.values[s], b_at, use_vis[s]);
            b_full[s] = spectral_metrics(m.values[s], b_at, use_full[s]);
            c_on_m[s] = c_at;
            r_on_m[s] = r_at;
            b_on_m[s] = b_at;
            c_params.push_back(params_json(node_params(table.grid, closest[s])));
            r_params.push_back(params_json(rec.inverse[s].params));
            occlusion[s] = rec.inverse[s].occlusion;
            residual[s] = rec.inverse[s].residual_de00;
            in_gamut[s] = rec.inverse[s].in_gamut;
        }
        json closest_j = {{"node", closest}, {"params", c_params}, {"vis", metrics_columns(c_vis)},
                          {"full", metrics_columns(c_full)}};
        json recovered_j = {{"params", r_params},         {"occlusion", occlusion},
                            {"residual_de00", residual},  {"in_gamut", in_gamut},
                            {"vis", metrics_columns(r_vis)}, {"full", metrics_columns(r_full)}};
        json baseline_j = {{"fit_on", base.fit_on}, {"vis", metrics_columns(b_vis)}, {"full", metrics_columns(b_full)}};
        for (auto [j, at] : {std::pair<json*, const std::vector<std::vector<double>>*>{&closest_j, &c_on_m},
                             {&recovered_j, &r_on_m},
                             {&baseline_j, &b_on_m}})
        {
            const json nir = nir_columns(m, *at, use_full);  // kept alive: items() refers to it
            for (auto& [k, v] : nir.items()) (*j)["full"][k] = v;
        }
        json summary;
        for (const char* range : {"vis", "full"}) {
            summary["closest"][range] = metrics_summary(closest_j[range]);
            summary["recovered"][range] = metrics_summary(recovered_j[range]);
            summary["baseline"][range] = metrics_summary(baseline_j[range]);
        }
        std::vector<size_t> order(S);
        std::iota(order.begin(), order.end(), size_t(0));
        std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
            const double ra = std::isnan(r_full[a].rms) ? -1 : r_full[a].rms;
            const double rb = std::isnan(r_full[b].rms) ? -1 : r_full[b].rms;
            return ra > rb || (ra == rb && a < b);
        });
        json worst = json::array();
        for (size_t k = 0; k < std::min(o.worst_cases, S); ++k) {
            const size_t s = order[k];
            std::vector<bool> mask(m.measured[s].begin(), m.measured[s].end());
            worst.push_back({{"index", s},
                             {"name", m.names[s]},
                             {"wavelength_nm", m.wavelength_nm},
                             {"measured", m.values[s]},
                             {"measured_mask", mask},
                             {"recovered", r_spec[s]},
                             {"closest", c_spec[s]},
                             {"recovered_rms_full", r_full[s].rms},
                             {"closest_rms_full", c_full[s].rms}});
        }
        out["sets"].push_back({{"label", set.label},
                               {"path", m.path},
                               {"count", S},
                               {"names", m.names},
                               {"measured_range_nm", {set.measured_min_nm, set.measured_max_nm}},
                               {"closest", closest_j},
                               {"recovered", recovered_j},
                               {"baseline", baseline_j},
                               {"summary", summary},
                               {"worst", worst},
                               {"notes", m.notes}});
    }
    return out;
}

}  // namespace skinspace
