// RgbCache::build: the gate (which lattice points are near the table's gamut), the solve by the
// table inverse, the continuation passes, the consistency passes and the cell check.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/srgb.h"
#include "inverse/rgb_cache.h"

namespace skinspace {

namespace {

// Lattice cells added around the table's colours on every axis, and the dilation of the
// solved region: the fit is still well defined a little outside the gamut (best match), and
// these points give the cells at the gamut's border a full set of corners.
constexpr int kPadCells = 2;
// Gate samples: a table with fewer nodes is sub-sampled in u so that its colours fill the
// chromaticity plane of the lattice without holes (the default table needs no sub-sampling).
constexpr double kGateSamples = 150000;
// Interpolation error at a cell's centre (dE00) up to which the cell is trusted without
// refinement (check_cells): the median closure target of issue 4.
constexpr double kCellCheckDe00 = 0.05;

// (w, c1, c2) of a positive linear sRGB colour.
Eigen::Vector3d lattice_coord(const Eigen::Vector3d& rgb) {
    Eigen::Vector3d l = rgb.array().log();
    return {(l[0] + l[1] + l[2]) / 3.0, l[0] - l[1], l[1] - l[2]};
}

Eigen::Vector3d lattice_rgb(double w, double c1, double c2) {
    double lg = w - (c1 - c2) / 3.0;
    return {std::exp(lg + c1), std::exp(lg), std::exp(lg - c2)};
}

// Table colours for the gate (positive channels only), as lattice coordinates.
std::vector<Eigen::Vector3d> gate_samples(const ForwardMap& forward) {
    const SkinTable& t = forward.table();
    std::vector<Eigen::Vector3d> out;
    int s = std::max(1, int(std::ceil(std::pow(kGateSamples / double(t.nodes()), 1.0 / kParamCount))));
    if (s == 1) {
        for (size_t i = 0; i < t.nodes(); ++i) {
            Eigen::Vector3d rgb(t.rgb_linear[3 * i], t.rgb_linear[3 * i + 1], t.rgb_linear[3 * i + 2]);
            if (rgb.minCoeff() > 0) out.push_back(lattice_coord(rgb));
        }
        return out;
    }
    std::array<int, kParamCount> m;
    size_t total = 1;
    for (int d = 0; d < kParamCount; ++d) {
        m[d] = (t.grid.axes[d].nodes - 1) * s + 1;
        total *= size_t(m[d]);
    }
    out.resize(total);
    std::vector<char> ok(total);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < long(total); ++i) {
        size_t rest = size_t(i);
        WarpedParams u;
        for (int d = kParamCount - 1; d >= 0; --d) {
            size_t j = rest % size_t(m[d]);
            rest /= size_t(m[d]);
            u[d] = forward.u_min(d) + (forward.u_max(d) - forward.u_min(d)) * double(j) / (m[d] - 1);
        }
        Eigen::Vector3d rgb = xyz_to_linear_srgb(forward.xyz_warped(u));
        ok[size_t(i)] = rgb.minCoeff() > 0;
        if (ok[size_t(i)]) out[size_t(i)] = lattice_coord(rgb);
    }
    size_t k = 0;
    for (size_t i = 0; i < total; ++i)
        if (ok[i]) out[k++] = out[i];
    out.resize(k);
    return out;
}

}  // namespace

RgbCache RgbCache::build(const InverseMap& inverse, const RgbCacheOptions& opt) {
    inverse.warm_up();  // before the parallel solves (inverse_map.h)
    if (opt.resolution < 4 || opt.resolution > 512)
        throw std::invalid_argument("RgbCache: resolution = " + std::to_string(opt.resolution) +
                                    " is outside [4, 512]");
    if (!(opt.min_occlusion > 0 && opt.min_occlusion <= 1))
        throw std::invalid_argument("RgbCache: min_occlusion = " + std::to_string(opt.min_occlusion) +
                                    " is outside (0, 1]");
    const ForwardMap& forward = inverse.forward();
    const SkinTable& t = forward.table();
    RgbCache c;
    c.m_n = opt.resolution;
    c.m_min_occlusion = opt.min_occlusion;
    c.m_in_gamut_de00 = inverse.options().in_gamut_de00;
    c.m_table_id = table_identity(t);
    c.m_inverse_id = inverse.identity();
    c.m_table_created = t.provenance.created_utc;
    for (int d = 0; d < kParamCount; ++d) c.m_warp[d] = t.grid.axes[d].warp;

    const std::vector<Eigen::Vector3d> samples = gate_samples(forward);
    if (samples.empty()) throw std::invalid_argument("RgbCache: the table has no colour with positive channels");
    Eigen::Vector3d lo = samples[0], hi = samples[0];
    for (const auto& q : samples) {
        lo = lo.cwiseMin(q);
        hi = hi.cwiseMax(q);
    }
    const double ln_omin = std::log(opt.min_occlusion);
    lo[0] += ln_omin;
    const int n = c.m_n;
    for (int k = 0; k < 3; ++k) {
        // A degenerate range (a one-colour table) still gets a cell of finite size.
        double range = std::max(hi[k] - lo[k], 1e-3);
        c.m_step[k] = range / double(n - 1 - 2 * kPadCells);
        c.m_min[k] = lo[k] - kPadCells * c.m_step[k];
    }
    c.init_derived();

    // Gate: per chromaticity cell, the w range of the table colours there, dilated.
    const size_t n2 = size_t(n) * size_t(n);
    std::vector<double> wmin(n2, INFINITY), wmax(n2, -INFINITY);
    auto cell = [&](double v, int k) {
        return std::clamp(int(std::lround((v - c.m_min[k]) / c.m_step[k])), 0, n - 1);
    };
    for (const auto& q : samples) {
        size_t j = size_t(cell(q[1], 1)) * n + size_t(cell(q[2], 2));
        wmin[j] = std::min(wmin[j], q[0]);
        wmax[j] = std::max(wmax[j], q[0]);
    }
    std::vector<double> dmin(n2, INFINITY), dmax(n2, -INFINITY);
    for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
            for (int da = -kPadCells; da <= kPadCells; ++da)
                for (int db = -kPadCells; db <= kPadCells; ++db) {
                    int a2 = a + da, b2 = b + db;
                    if (a2 < 0 || b2 < 0 || a2 >= n || b2 >= n) continue;
                    size_t j = size_t(a2) * n + size_t(b2), i = size_t(a) * n + size_t(b);
                    dmin[i] = std::min(dmin[i], wmin[j]);
                    dmax[i] = std::max(dmax[i], wmax[j]);
                }
    // Every lattice point is solved: those off the gamut get their projection (the fit's closure
    // stage, refine.h: the nearest colour the model makes, dE76), so a colour anywhere in the
    // lattice starts from a solved cell instead of a fit from scratch (issue 13). The gate above
    // (wmin / wmax) only sets the order of the work: points near the gamut first.
    std::vector<size_t> todo, far;
    for (int iw = 0; iw < n; ++iw) {
        double w = c.m_min[0] + iw * c.m_step[0];
        for (size_t j = 0; j < n2; ++j) {
            const bool near = dmax[j] >= dmin[j] && w >= dmin[j] + ln_omin - kPadCells * c.m_step[0] &&
                              w <= dmax[j] + kPadCells * c.m_step[0];
            (near ? todo : far).push_back(size_t(iw) * n2 + j);
        }
    }
    todo.insert(todo.end(), far.begin(), far.end());
    c.m_x.assign(size_t(n) * n2 * Slot::stride, 0.0f);
    c.m_aux.assign(size_t(n) * n2 * AuxSlot::stride, 0.0f);
    if (opt.progress)
        std::fprintf(stderr, "build-cache: %d^3 lattice, solving %zu points (%zu near the gamut)\n", n, todo.size(),
                     todo.size() - far.size());
    std::atomic<size_t> done{0};
#pragma omp parallel for schedule(dynamic, 64)
    for (long i = 0; i < long(todo.size()); ++i) {
        const size_t p = todo[size_t(i)];
        InverseResult r = inverse.invert(c.point_rgb(p));
        WarpedParams u = forward.to_warped(r.params);
        float* x = &c.m_x[p * Slot::stride];
        for (int d = 0; d < kParamCount; ++d) x[d] = float(u[d]);
        x[Slot::ln_o] = float(std::log(r.occlusion));
        x[Slot::valid] = 1.0f;
        float* a = &c.m_aux[p * AuxSlot::stride];
        for (int d = 0; d < kParamCount; ++d) a[d] = float(r.uncertainty[d]);
        a[kParamCount] = float(r.occlusion_uncertainty);
        a[AuxSlot::residual] = float(r.residual_de00);
        size_t k = ++done;
        if (opt.progress && k % (todo.size() / 10 + 1) == 0)
            std::fprintf(stderr, "build-cache: %zu / %zu points\n", k, todo.size());
    }
    c.continuation(inverse, todo, opt);
    c.consistency(inverse, todo, opt);
    c.check_cells(inverse, opt);
    return c;
}

Eigen::Vector3d RgbCache::point_rgb(size_t p) const {
    const size_t n = size_t(m_n), iw = p / (n * n), ic1 = (p / n) % n, ic2 = p % n;
    return lattice_rgb(m_min[0] + double(iw) * m_step[0], m_min[1] + double(ic1) * m_step[1],
                       m_min[2] + double(ic2) * m_step[2]);
}

void RgbCache::continuation(const InverseMap& inverse, const std::vector<size_t>& todo, const RgbCacheOptions& opt) {
    // The kNN start of each point picks its basin of the fit independently, so neighbours can
    // end in different local minima of the same cost. Each pass re-fits every point from its
    // own and its six neighbours' solutions and keeps the lowest cost (Jacobi: reads the
    // previous pass only, so the result does not depend on the thread count). Where the
    // global minimum itself jumps, the jump stays; check_cells() flags those cells.
    const ForwardMap& forward = inverse.forward();
    const InverseOptions& io = inverse.options();
    const long n = m_n, n2 = n * n;
    const long step[6] = {-n2, n2, -n, n, -1, 1};
    for (int pass = 0; pass < opt.continuation_passes; ++pass) {
        std::vector<float> prev = m_x;
        std::atomic<size_t> changed{0};
#pragma omp parallel for schedule(dynamic, 64)
        for (long i = 0; i < long(todo.size()); ++i) {
            const long p = long(todo[size_t(i)]);
            const long iw = p / n2, ic1 = (p / n) % n, ic2 = p % n;
            const long idx[3] = {iw, ic1, ic2};
            const Eigen::Vector3d rgb = point_rgb(size_t(p));
            const Eigen::Vector3d lab = xyz_to_lab(linear_srgb_to_xyz(rgb), forward.white_xyz());
            const FitPrior prior = inverse.prior_for(rgb);
            FitResult best;
            best.cost = INFINITY;
            int best_j = -1;
            for (int j = -1; j < 6; ++j) {
                long q = p;
                if (j >= 0) {
                    long t = idx[j / 2] + (j % 2 ? 1 : -1);
                    if (t < 0 || t >= n) continue;
                    q = p + step[j];
                }
                const float* xq = &prev[size_t(q) * Slot::stride];
                if (xq[Slot::valid] <= 0) continue;
                FitVector x0;
                for (int k = 0; k < kFitDims; ++k) x0[k] = double(xq[k]);
                FitResult f = refine_fit(forward, lab, x0, prior, io.max_iterations);
                // Strictly lower by a margin, so ties keep the point's own solution.
                if (f.cost < best.cost - (j >= 0 ? 1e-9 : 0.0)) {
                    best = f;
                    best_j = j;
                }
            }
            if (best_j < 0) continue;  // kept its own solution
            float* x = &m_x[size_t(p) * Slot::stride];
            for (int k = 0; k < kFitDims; ++k) x[k] = float(best.x[k]);
            m_aux[size_t(p) * AuxSlot::stride + AuxSlot::residual] = float(ciede2000(best.lab, lab));
            ++changed;
        }
        if (opt.progress)
            std::fprintf(stderr, "build-cache: continuation pass %d: %zu points moved to a lower-cost basin\n",
                         pass + 1, changed.load());
        if (changed == 0) break;
    }
}

void RgbCache::consistency(const InverseMap& inverse, const std::vector<size_t>& todo, const RgbCacheOptions& opt) {
    // Where a cell fails the check, its corners hold different members of the colour's family
    // of exact solutions (each the prior's own choice), and a lookup there interpolates between
    // them: a poor colour, a refit from far off the family, and parameters that jump between
    // neighbouring colours (continuity_tool; issue 13). Each pass moves every corner of such a
    // cell to the exact solution nearest the midpoint of its own prior fit and the mean of its
    // 6 neighbours' current solutions (nearest_fit): a screened smoothing on the family. The
    // anchor keeps the prior's choice where the neighbours agree with it (there the midpoint is
    // the point itself) and bounds the drift elsewhere. A move is kept only if it matches the
    // colour within kConsistencySlackDe00 of the point's prior fit. Corners of trusted cells
    // only are left as they are. Jacobi: each pass reads the previous one only, so the result
    // does not depend on the thread count.
    if (opt.consistency_passes <= 0) return;
    const ForwardMap& forward = inverse.forward();
    const InverseOptions& io = inverse.options();
    const long n = m_n, n2 = n * n;
    const long step[6] = {-n2, n2, -n, n, -1, 1};
    check_cells(inverse, opt);
    std::vector<char> free_point(points(), 0);
    for (long iw = 0; iw < n - 1; ++iw)
        for (long ic1 = 0; ic1 < n - 1; ++ic1)
            for (long ic2 = 0; ic2 < n - 1; ++ic2) {
                const size_t base = size_t(iw * n2 + ic1 * n + ic2);
                if (m_x[base * Slot::stride + Slot::trusted] > 0) continue;
                for (int c = 0; c < 8; ++c) free_point[base + m_corner[c] / Slot::stride] = 1;
            }
    for (size_t p = 0; p < points(); ++p) m_x[p * Slot::stride + Slot::trusted] = 0;  // check_cells() again below
    if (opt.progress)
        std::fprintf(stderr, "build-cache: consistency: %zu points are corners of untrusted cells\n",
                     size_t(std::count(free_point.begin(), free_point.end(), 1)));
    const std::vector<float> own = m_x, own_aux = m_aux;  // the prior's fits (after the continuation)
    for (int pass = 0; pass < opt.consistency_passes; ++pass) {
        const std::vector<float> prev = m_x;
        std::atomic<size_t> moved{0};
#pragma omp parallel for schedule(dynamic, 64)
        for (long i = 0; i < long(todo.size()); ++i) {
            const long p = long(todo[size_t(i)]);
            if (!free_point[size_t(p)] || prev[size_t(p) * Slot::stride + Slot::valid] <= 0) continue;
            const long idx[3] = {p / n2, (p / n) % n, p % n};
            FitVector mean = FitVector::Zero();
            int count = 0;
            for (int j = 0; j < 6; ++j) {
                const long t = idx[j / 2] + (j % 2 ? 1 : -1);
                if (t < 0 || t >= n) continue;
                const float* xq = &prev[size_t(p + step[j]) * Slot::stride];
                if (xq[Slot::valid] <= 0) continue;
                for (int k = 0; k < kFitDims; ++k) mean[k] += double(xq[k]);
                ++count;
            }
            if (count == 0) continue;
            const float* xo = &own[size_t(p) * Slot::stride];
            FitVector x0;
            for (int k = 0; k < kFitDims; ++k)
                x0[k] = (1 - kConsistencyPull) * double(xo[k]) + kConsistencyPull * mean[k] / count;
            const Eigen::Vector3d lab = xyz_to_lab(linear_srgb_to_xyz(point_rgb(size_t(p))), forward.white_xyz());
            const FitResult f = nearest_fit(forward, lab, x0, io.prior, kConsistencyWeight, io.max_iterations);
            const double residual = ciede2000(f.lab, lab);
            if (!(residual <= double(own_aux[size_t(p) * AuxSlot::stride + AuxSlot::residual]) + kConsistencySlackDe00))
                continue;
            float* x = &m_x[size_t(p) * Slot::stride];
            for (int k = 0; k < kFitDims; ++k) x[k] = float(f.x[k]);
            m_aux[size_t(p) * AuxSlot::stride + AuxSlot::residual] = float(residual);
            ++moved;
        }
        if (opt.progress)
            std::fprintf(stderr, "build-cache: consistency pass %d: %zu points moved\n", pass + 1, moved.load());
    }
}

void RgbCache::check_cells(const InverseMap& inverse, const RgbCacheOptions& opt) {
    // A cell is trusted without refinement when its 8 corners are solved and in gamut and the
    // interpolated parameters at its centre reproduce the centre's colour within
    // kCellCheckDe00: this catches both a basin jump across the cell and a strongly curved
    // inverse. The flag sits in the trusted slot of the cell's lower corner.
    const ForwardMap& forward = inverse.forward();
    const long n = m_n, n2 = n * n;
    std::atomic<size_t> good{0}, full{0};
#pragma omp parallel for schedule(dynamic, 16)
    for (long iw = 0; iw < n - 1; ++iw)
        for (long ic1 = 0; ic1 < n - 1; ++ic1)
            for (long ic2 = 0; ic2 < n - 1; ++ic2) {
                const size_t base = size_t(iw * n2 + ic1 * n + ic2);
                FitVector x = FitVector::Zero();
                bool all = true;
                double worst = 0;
                for (int c = 0; c < 8; ++c) {
                    const float* xc = &m_x[base * Slot::stride + m_corner[c]];
                    if (xc[Slot::valid] <= 0) {
                        all = false;
                        break;
                    }
                    for (int k = 0; k < kFitDims; ++k) x[k] += 0.125 * double(xc[k]);
                    worst = std::max(worst, double(m_aux[(base + m_corner[c] / Slot::stride) * AuxSlot::stride + AuxSlot::residual]));
                }
                if (!all) continue;
                ++full;
                const Eigen::Vector3d rgb = lattice_rgb(m_min[0] + (double(iw) + 0.5) * m_step[0],
                                                        m_min[1] + (double(ic1) + 0.5) * m_step[1],
                                                        m_min[2] + (double(ic2) + 0.5) * m_step[2]);
                WarpedParams u;
                for (int d = 0; d < kParamCount; ++d) u[d] = x[d];
                const Eigen::Vector3d lab = xyz_to_lab(std::exp(x[kParamCount]) * forward.xyz_warped(u), forward.white_xyz());
                const Eigen::Vector3d target = xyz_to_lab(linear_srgb_to_xyz(rgb), forward.white_xyz());
                // Off the gamut (a corner's fit not in gamut) the lookup should give the
                // projection: compare with the fit of the centre from the interpolated start
                // (the best match the model makes there) instead of with an exact match.
                double best = 0;
                if (!(worst < m_in_gamut_de00)) best = inverse.invert_from(rgb, x).residual_de00;
                if (ciede2000(lab, target) <= best + kCellCheckDe00) {
                    m_x[base * Slot::stride + Slot::trusted] = 1.0f;
                    ++good;
                }
            }
    if (opt.progress)
        std::fprintf(stderr, "build-cache: %zu cells with 8 solved corners, %zu trusted without refinement\n",
                     full.load(), good.load());
}

}  // namespace skinspace
