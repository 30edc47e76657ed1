// continuity_tool: is the inverse a continuous function of the colour? (issue 13)
//
// usage: continuity_tool [TABLE=lut/default.h5] [--colours N=1000] [--relative E=1e-3]
//                        [--method cache|flann|both] [--worst K=5] [--fallback-de D]
//                        [--closure-scale S] [--refine never|untrusted|always] [--seed-offset K=0]
//
// --fallback-de, --closure-scale: InverseOptions::fallback_de00, prior.closure_prior_scale (experiments; with method cache a cache for
// other options is built in memory, ~2 min).
// Colours: N tones uniform over the full table ranges (warped axes, inverse/typical_tones.h
// full_range_box, seed 31) and N typical tones (typical_tones, seed 32), each darkened by
// o ~ U[0.3, 1] (seed 33): colours of the forward map, so in gamut by construction. Each is
// perturbed once, channel c times (1 + E n_c) with n a random unit vector (seed 34), so the
// colour moves by E relative. Both are inverted through the Inverter the CLI uses (make_inverter:
// method cache with its default refinement, reading / building <table>.cache; and flann).
// Prints, per parameter and occlusion, the change as % of the axis' span (natural units; the
// table's range, occlusion (0, 1]) median and p99 over the pairs in gamut (targets: median
// <= 0.5 %, p99 <= 3 %), the per-pair maximum over the six axes, and the K worst pairs.
// --refine: method cache's refinement (the CLI's default untrusted; never = the trilinear
// lookup alone, continuous by construction where the cell's corners are solved).
// Per pair it also prints the family's floor (family_floor below): the least largest-axis change
// any inverse that matches both colours exactly must make, to first order; the change over the
// pairs whose floor is within the 3 % target (where the solution family allows continuity);
// and the closure (fit residual) of the unperturbed colours.
// --seed-offset: adds K to every seed, a second set of colours for tuning (kNearWeight,
// kConsistencyPull, kConsistencyWeight and kFamilySpan (rgb_cache.h) were chosen on K = 1000;
// the figures reported are K = 0).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "color/cielab.h"
#include "color/srgb.h"
#include "core/paths.h"
#include "inverse/inverter.h"
#include "inverse/typical_tones.h"
#include "table/table_io.h"

using namespace skinspace;

namespace {

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return NAN;
    std::sort(v.begin(), v.end());
    double pos = q * double(v.size() - 1);
    size_t i = size_t(pos);
    return i + 1 < v.size() ? v[i] + (pos - double(i)) * (v[i + 1] - v[i]) : v[i];
}

std::array<double, kFitDims> as_array(const InverseResult& r) {
    auto p = params_to_array(r.params);
    return {p[0], p[1], p[2], p[3], p[4], r.occlusion};
}

// The family's floor for one pair: the least largest-axis change (% of span) that any inverse
// matching both colours exactly must make, to first order at the solution p of colour a. With
// a_k = dLab/d(axis k, in % of its span) (central differences through the forward map), a
// change dx matches the colour change dt when sum_k a_k dx_k = dt; the least max |dx_k| is the
// gauge of dt in the zonotope sum_k [-a_k, a_k], whose facet normals are a_i x a_j:
//     floor = max over i < j of |dt . n_ij| / sum_k |a_k . n_ij|,   n_ij = a_i x a_j.
// The box bounds are ignored (a lower bound still). Where the floor itself exceeds the target,
// the family does not allow continuity there (issue 13: "where the solution family allows").
double family_floor(const ForwardMap& f, const std::array<double, kFitDims>& p, const std::array<double, kFitDims>& span,
                    const Eigen::Vector3d& dt) {
    auto lab_of = [&](std::array<double, kFitDims> q) {
        for (int d = 0; d < kParamCount; ++d)
            q[d] = std::clamp(q[d], f.table().grid.axes[size_t(d)].min, f.table().grid.axes[size_t(d)].max);
        const SkinParams sp = array_to_params({q[0], q[1], q[2], q[3], q[4]});
        return xyz_to_lab(q[kParamCount] * f.color(sp).xyz, f.white_xyz());
    };
    constexpr double kStepPercent = 0.01;  // of the span: far below a table cell
    std::array<Eigen::Vector3d, kFitDims> col;
    for (int k = 0; k < kFitDims; ++k) {
        auto hi = p, lo = p;
        const double h = kStepPercent / 100.0 * span[k];
        hi[k] += h;
        lo[k] -= h;
        col[k] = (lab_of(hi) - lab_of(lo)) / (2 * kStepPercent);
    }
    double best = 0;
    for (int i = 0; i < kFitDims; ++i)
        for (int j = i + 1; j < kFitDims; ++j) {
            const Eigen::Vector3d nij = col[i].cross(col[j]);
            double den = 0;
            for (int k = 0; k < kFitDims; ++k) den += std::abs(col[k].dot(nij));
            if (den > 0) best = std::max(best, std::abs(dt.dot(nij)) / den);
        }
    return best;
}

void measure(const Inverter& inv, const char* set_name, const std::vector<float>& a, const std::vector<float>& b,
             size_t worst_k) {
    const size_t n = a.size() / 3;
    std::vector<InverseResult> ra(n), rb(n);
    inv.invert(a.data(), n, ra.data());
    inv.invert(b.data(), n, rb.data());
    std::array<double, kFitDims> span;
    for (int d = 0; d < kParamCount; ++d) span[d] = inv.forward().table().grid.axes[size_t(d)].max - inv.forward().table().grid.axes[size_t(d)].min;
    span[kParamCount] = 1.0;
    std::array<std::vector<double>, kFitDims> change;
    std::vector<std::pair<double, size_t>> worst;
    std::vector<double> floor_pct;  // the family's floor, per entry of worst
    const ForwardMap& f = inv.forward();
    size_t skipped = 0;
    for (size_t i = 0; i < n; ++i) {
        if (!ra[i].in_gamut || !rb[i].in_gamut) {
            ++skipped;
            continue;
        }
        auto pa = as_array(ra[i]), pb = as_array(rb[i]);
        double m = 0;
        for (int d = 0; d < kFitDims; ++d) {
            double c = 100.0 * std::abs(pb[d] - pa[d]) / span[d];
            change[d].push_back(c);
            m = std::max(m, c);
        }
        worst.push_back({m, i});
        const Eigen::Vector3d lab_a = xyz_to_lab(linear_srgb_to_xyz(Eigen::Vector3d(a[3 * i], a[3 * i + 1], a[3 * i + 2])), f.white_xyz());
        const Eigen::Vector3d lab_b = xyz_to_lab(linear_srgb_to_xyz(Eigen::Vector3d(b[3 * i], b[3 * i + 1], b[3 * i + 2])), f.white_xyz());
        floor_pct.push_back(family_floor(f, pa, span, lab_b - lab_a));
    }
    std::vector<double> maxc, residual;
    for (const auto& w : worst) maxc.push_back(w.first);
    for (size_t i = 0; i < n; ++i) residual.push_back(ra[i].residual_de00);
    std::printf("  %s: %zu pairs in gamut (%zu skipped); change, %% of axis span, median / p99 (targets 0.5 / 3):\n",
                set_name, worst.size(), skipped);
    for (int d = 0; d < kFitDims; ++d)
        std::printf("    %-16s %.4f / %.3f   max %.3f\n", d < kParamCount ? kParamNames[size_t(d)] : kOcclusionName,
                    quantile(change[d], 0.5), quantile(change[d], 0.99), quantile(change[d], 1.0));
    std::printf("    %-16s %.4f / %.3f   max %.3f\n", "max over axes", quantile(maxc, 0.5), quantile(maxc, 0.99),
                quantile(maxc, 1.0));
    // Where the family allows: the pairs whose floor is within the target.
    constexpr double kTargetP99Percent = 3.0;
    std::vector<double> allowed;
    size_t above_floor = 0;
    for (size_t w = 0; w < worst.size(); ++w) {
        if (floor_pct[w] <= kTargetP99Percent) allowed.push_back(worst[w].first);
        if (worst[w].first > 2 * floor_pct[w] + 0.5) ++above_floor;
    }
    std::printf("    family floor (least max change of an exact inverse, first order): median / p99 %.4f / %.3f; "
                "%zu pairs above %.0f %%\n",
                quantile(floor_pct, 0.5), quantile(floor_pct, 0.99), worst.size() - allowed.size(), kTargetP99Percent);
    std::printf("    max over axes where the floor <= %.0f %% (%zu pairs): median / p99 %.4f / %.3f   max %.3f; "
                "%zu pairs above 2 x floor + 0.5 %%\n",
                kTargetP99Percent, allowed.size(), quantile(allowed, 0.5), quantile(allowed, 0.99), quantile(allowed, 1.0),
                above_floor);
    std::printf("    closure of the unperturbed colours, residual dE00 median / p99 / max: %.4f / %.4f / %.3f\n",
                quantile(residual, 0.5), quantile(residual, 0.99), quantile(residual, 1.0));
    std::vector<size_t> order(worst.size());
    for (size_t w = 0; w < order.size(); ++w) order[w] = w;
    std::sort(order.begin(), order.end(), [&](size_t x, size_t y) { return worst[x].first > worst[y].first; });
    for (size_t w = 0; w < std::min(worst_k, worst.size()); ++w) {
        const size_t i = worst[order[w]].second;
        auto pa = as_array(ra[i]), pb = as_array(rb[i]);
        std::printf("    worst %zu: %.2f %% (floor %.2f) at rgb (%.5g, %.5g, %.5g): (", w + 1, worst[order[w]].first,
                    floor_pct[order[w]], a[3 * i], a[3 * i + 1], a[3 * i + 2]);
        for (int d = 0; d < kFitDims; ++d) std::printf("%s%.4g", d ? ", " : "", pa[d]);
        std::printf(") res %.3f -> (", ra[i].residual_de00);
        for (int d = 0; d < kFitDims; ++d) std::printf("%s%.4g", d ? ", " : "", pb[d]);
        std::printf(") res %.3f\n", rb[i].residual_de00);
    }
}

}  // namespace

int main(int argc, char** argv) try {
    std::string path = default_table_path(), method = "both", refine = "untrusted";
    size_t n = 1000, worst_k = 5;
    double rel = 1e-3, fallback_de = NAN, closure_scale = NAN;
    unsigned long seed_offset = 0;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
            return argv[++i];
        };
        if (a == "--colours") n = std::stoul(next());
        else if (a == "--relative") rel = std::stod(next());
        else if (a == "--method") method = next();
        else if (a == "--worst") worst_k = std::stoul(next());
        else if (a == "--fallback-de") fallback_de = std::stod(next());
        else if (a == "--closure-scale") closure_scale = std::stod(next());
        else if (a == "--refine") refine = next();
        else if (a == "--seed-offset") seed_offset = std::stoul(next());
        else if (!a.empty() && a[0] == '-') throw std::invalid_argument("unknown option " + a);
        else path = a;
    }
    if (method != "cache" && method != "flann" && method != "both")
        throw std::invalid_argument("--method " + method + " is not one of: cache, flann, both");
    auto table = std::make_shared<const SkinTable>(read_table(path, TableReadOptions{false}));
    InverterTables tables;
    tables.forward = std::make_shared<const ForwardMap>(table);
    const ForwardMap& f = *tables.forward;
    std::printf("table %s; %zu colours per set, perturbed by %g relative\n", path.c_str(), n, rel);

    std::mt19937_64 orng(33 + seed_offset), prng(34 + seed_offset);
    std::uniform_real_distribution<double> O(0.3, 1.0);
    std::normal_distribution<double> G(0.0, 1.0);
    auto make_pairs = [&](const std::vector<SkinParams>& tones, std::vector<float>& a, std::vector<float>& b) {
        a.resize(3 * tones.size());
        b.resize(3 * tones.size());
        for (size_t i = 0; i < tones.size(); ++i) {
            Eigen::Vector3d c = O(orng) * f.color(tones[i]).rgb_linear;
            Eigen::Vector3d d(G(prng), G(prng), G(prng));
            d.normalize();
            for (int k = 0; k < 3; ++k) {
                a[3 * i + k] = float(c[k]);
                b[3 * i + k] = float(c[k] * (1 + rel * d[k]));
            }
        }
    };
    std::vector<float> full_a, full_b, typ_a, typ_b;
    make_pairs(box_tones(f, n, 31 + seed_offset, full_range_box()), full_a, full_b);
    make_pairs(typical_tones(f, n, 32 + seed_offset), typ_a, typ_b);

    InverterSetup setup;
    setup.table_path = path;
    setup.refine = parse_cache_refine(refine, "--refine");
    if (std::isfinite(fallback_de)) setup.inverse.fallback_de00 = fallback_de;
    if (std::isfinite(closure_scale)) setup.inverse.prior.closure_prior_scale = closure_scale;
    tables.inverse = std::make_shared<const InverseMap>(tables.forward, setup.inverse);
    for (const char* m : {"cache", "flann"}) {
        if (method != "both" && method != m) continue;
        setup.method = parse_inverse_method(m);
        auto inv = make_inverter(setup, tables);
        std::printf("\n[%s]\n", m);
        measure(*inv, "full table ranges", full_a, full_b, worst_k);
        measure(*inv, "typical tones", typ_a, typ_b, worst_k);
    }
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "continuity_tool: error: %s\n", e.what());
    return 1;
}
