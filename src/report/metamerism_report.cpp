#include "report/metamerism_report.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/color_matcher.h"
#include "inverse/knn_index.h"
#include "report/similarity_report.h"
#include "report/spectral_metrics.h"

namespace skinspace {
namespace {

using nlohmann::json;

json stats(const std::vector<double>& v) { return distribution_summary(v); }

json params_json(const SkinParams& p) {
    return json::array({p.melanin, p.eumelanin_ratio, p.blood, p.oxygenation, p.thickness_um});
}

struct Pair {
    size_t a = 0, b = 0;
    double de_ref = 0, max_index = 0;
};

}  // namespace

json metamerism_report(const ReportTable& t, const InverseMap* inverse, const std::vector<MeasuredSet>& sets,
                       const MetamerismOptions& o) {
    if (!sets.empty() && !inverse) throw std::invalid_argument("metamerism_report: measured sets need an inverse map");
    if (o.pair_knn < 1) throw std::invalid_argument("metamerism_report: pair_knn must be >= 1");
    const SkinTable& table = *t.table;
    std::vector<std::string> names{o.reference};
    names.insert(names.end(), o.test_illuminants.begin(), o.test_illuminants.end());
    const size_t I = names.size();
    std::vector<Illuminant> ills;
    for (const std::string& n : names) ills.push_back(load_illuminant(n));
    const Observer observer = load_observer("2");
    std::vector<ColorMatcher> table_matchers;
    for (const Illuminant& il : ills) table_matchers.emplace_back(table.wavelengths_nm, il, observer);

    json out;
    out["kind"] = "metamerism";
    out["reference"] = o.reference;
    out["illuminants"] = o.test_illuminants;
    out["table"] = {{"path", t.path}, {"nodes", table.nodes()}, {"wavelength_nm", table.wavelengths_nm}};
    out["sets"] = json::array();

    for (const MeasuredSet& set : sets) {
        const MeasuredSpectra& m = set.spectra;
        const size_t S = m.size();
        const RecoveredSet rec = recover_spectra(*inverse, m);
        std::vector<Eigen::MatrixX3d> xyz_m(I), xyz_r(I);
        for (size_t k = 0; k < I; ++k) {
            const ColorMatcher cm(m.wavelength_nm, ills[k], observer);
            xyz_m[k] = cm.xyz(m.rows());
            xyz_r[k] = table_matchers[k].xyz(rec.spectra);
        }
        json de = json::object(), index = json::object(), summary = json::object();
        for (size_t k = 0; k < I; ++k) {
            const Eigen::Vector3d& white = table_matchers[k].white_xyz();
            std::vector<double> d(S), mi(S);
            for (size_t s = 0; s < S; ++s) {
                const Eigen::Index r = Eigen::Index(s);
                const Eigen::Vector3d m_t = xyz_m[k].row(r).transpose(), r_t = xyz_r[k].row(r).transpose();
                d[s] = ciede2000(xyz_to_lab(m_t, white), xyz_to_lab(r_t, white));
                mi[s] = special_metamerism_index(xyz_m[0].row(r).transpose(), xyz_r[0].row(r).transpose(), m_t,
                                                 r_t, white);
            }
            de[names[k]] = d;
            summary[names[k]]["de00"] = stats(d);
            if (k > 0) {
                index[names[k]] = mi;
                summary[names[k]]["index"] = stats(mi);
            }
        }
        json rec_params = json::array();
        std::vector<double> occlusion(S), residual(S);
        for (size_t s = 0; s < S; ++s) {
            rec_params.push_back(params_json(rec.inverse[s].params));
            occlusion[s] = rec.inverse[s].occlusion;
            residual[s] = rec.inverse[s].residual_de00;
        }
        out["sets"].push_back({{"label", set.label},
                               {"path", m.path},
                               {"count", S},
                               {"names", m.names},
                               {"recovered", {{"params", rec_params}, {"occlusion", occlusion}, {"residual_de00", residual}}},
                               {"de00", de},
                               {"index", index},
                               {"summary", summary},
                               {"notes", m.notes}});
    }

    // Part 2: node XYZ under every illuminant (N x 3 per illuminant).
    const size_t N = table.nodes(), W = table.wavelengths();
    std::vector<std::vector<float>> node_xyz(I, std::vector<float>(3 * N));
    std::vector<Eigen::MatrixX3f> weights;
    for (const ColorMatcher& cm : table_matchers) weights.push_back(cm.weights().cast<float>());
    for_each_node_block(table, o.block_nodes, [&](size_t first, size_t n, const float* spectra) {
        const Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> R(
            spectra, Eigen::Index(n), Eigen::Index(W));
        for (size_t k = 0; k < I; ++k) {
            const Eigen::MatrixX3f xyz = R * weights[k];
            for (size_t r = 0; r < n; ++r)
                for (int c = 0; c < 3; ++c) node_xyz[k][3 * (first + r) + size_t(c)] = xyz(Eigen::Index(r), c);
        }
    });
    auto xyz_of = [&](size_t k, size_t node) {
        const float* p = &node_xyz[k][3 * node];
        return Eigen::Vector3d(p[0], p[1], p[2]);
    };
    std::vector<float> lab_ref(3 * N);
    for (size_t i = 0; i < N; ++i) {
        const Eigen::Vector3d l = xyz_to_lab(xyz_of(0, i), table_matchers[0].white_xyz());
        for (int c = 0; c < 3; ++c) lab_ref[3 * i + size_t(c)] = float(l[c]);
    }
    const KnnIndex index(lab_ref);
    const size_t k_query = size_t(o.pair_knn) + 1;  // the node itself comes first
    std::vector<std::vector<Pair>> found(N);
#pragma omp parallel for schedule(dynamic, 256)
    for (long long ii = 0; ii < (long long)N; ++ii) {
        const size_t i = size_t(ii);
        std::vector<size_t> idx(k_query);
        std::vector<float> d2(k_query);
        const size_t k = index.knn(&lab_ref[3 * i], k_query, idx.data(), d2.data());
        const Eigen::Vector3d li(lab_ref[3 * i], lab_ref[3 * i + 1], lab_ref[3 * i + 2]);
        for (size_t j = 0; j < k; ++j) {
            const size_t b = idx[j];
            if (b <= i) continue;  // each unordered pair once (and not the node itself)
            const Eigen::Vector3d lb(lab_ref[3 * b], lab_ref[3 * b + 1], lab_ref[3 * b + 2]);
            const double d = ciede2000(li, lb);
            if (d <= o.match_de00) found[i].push_back({i, b, d, 0});
        }
    }
    std::vector<Pair> pairs;
    for (auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
    std::vector<std::vector<double>> pair_index(I);
    for (size_t k = 1; k < I; ++k) pair_index[k].resize(pairs.size());
#pragma omp parallel for schedule(static)
    for (long long pp = 0; pp < (long long)pairs.size(); ++pp) {
        Pair& p = pairs[size_t(pp)];
        for (size_t k = 1; k < I; ++k) {
            const double mi = special_metamerism_index(xyz_of(0, p.a), xyz_of(0, p.b), xyz_of(k, p.a), xyz_of(k, p.b),
                                                       table_matchers[k].white_xyz());
            pair_index[k][size_t(pp)] = mi;
            p.max_index = std::max(p.max_index, mi);
        }
    }
    json pj;
    pj["match_de00"] = o.match_de00;
    pj["pair_knn"] = o.pair_knn;
    pj["count"] = pairs.size();
    double hist_max = 0;
    for (size_t k = 1; k < I; ++k)
        for (double v : pair_index[k]) hist_max = std::max(hist_max, v);
    hist_max = hist_max > 0 ? hist_max * 1.0001 : 1.0;
    std::vector<double> edges;
    for (int b = 0; b <= o.hist_bins; ++b) edges.push_back(hist_max * b / o.hist_bins);
    pj["index_hist"]["edges"] = edges;
    for (size_t k = 1; k < I; ++k) {
        pj["index_summary"][names[k]] = stats(pair_index[k]);
        std::vector<long long> counts(size_t(o.hist_bins), 0);
        for (double v : pair_index[k])
            ++counts[size_t(std::clamp(int(v / hist_max * o.hist_bins), 0, o.hist_bins - 1))];
        pj["index_hist"]["counts"][names[k]] = counts;
    }
    std::vector<size_t> order(pairs.size());
    std::iota(order.begin(), order.end(), size_t(0));
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) {
        return pairs[a].max_index > pairs[b].max_index || (pairs[a].max_index == pairs[b].max_index && a < b);
    });
    // Typical skin: the box of FitPrior (MODEL.md "typical skin"), the same one the inverse uses.
    const FitPrior prior;
    auto typical = [&](size_t node) {
        const auto v = params_to_array(node_params(table.grid, node));
        for (int a = 0; a < kParamCount; ++a)
            if (v[size_t(a)] < prior.typical_min[size_t(a)] - 1e-9 || v[size_t(a)] > prior.typical_max[size_t(a)] + 1e-9)
                return false;
        return true;
    };
    auto pick = [&](bool typical_only) {
        std::vector<bool> used(N, false);
        json list = json::array();
        for (size_t q : order) {
            if (list.size() >= o.top_pairs) break;
            const Pair& p = pairs[q];
            if (used[p.a] || used[p.b]) continue;
            if (typical_only && !(typical(p.a) && typical(p.b))) continue;
            used[p.a] = used[p.b] = true;
            json idx_j, de_j;
            for (size_t k = 1; k < I; ++k) {
                const Eigen::Vector3d& white = table_matchers[k].white_xyz();
                idx_j[names[k]] = pair_index[k][q];
                de_j[names[k]] = ciede2000(xyz_to_lab(xyz_of(k, p.a), white), xyz_to_lab(xyz_of(k, p.b), white));
            }
            std::vector<float> sa(W), sb(W);
            table.spectrum(p.a, sa.data());
            table.spectrum(p.b, sb.data());
            list.push_back({{"nodes", {p.a, p.b}},
                            {"params", {params_json(node_params(table.grid, p.a)), params_json(node_params(table.grid, p.b))}},
                            {"de00_reference", p.de_ref},
                            {"index", idx_j},
                            {"de00", de_j},
                            {"max_index", p.max_index},
                            {"spectra", {std::vector<double>(sa.begin(), sa.end()), std::vector<double>(sb.begin(), sb.end())}}});
        }
        return list;
    };
    pj["top"] = pick(false);
    pj["top_typical"] = pick(true);
    pj["typical_min"] = prior.typical_min;
    pj["typical_max"] = prior.typical_max;
    out["pairs"] = pj;
    return out;
}

}  // namespace skinspace
