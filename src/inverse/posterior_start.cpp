#include "inverse/posterior_start.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace skinspace {

namespace {
// Floor before ln(): far below any table colour; only keeps the arithmetic finite.
constexpr double kLogFloor = 1e-6;
// Empty cells kept around the draws' chromaticity box, so the blur has room to fall off and a
// colour just outside the box still interpolates towards zero weight.
constexpr int kPadCells = 6;

// One separable Gaussian pass along a strided line of `n` points, all kSums channels.
template <int S>
void blur_line(double* data, int n, size_t stride, const std::vector<double>& kernel, std::vector<double>& tmp) {
    int r = int(kernel.size()) / 2;
    tmp.assign(size_t(n) * S, 0.0);
    for (int i = 0; i < n; ++i) {
        const double* src = data + size_t(i) * stride;
        bool any = false;
        for (int s = 0; s < S; ++s) any |= src[s] != 0;
        if (!any) continue;
        for (int k = -r; k <= r; ++k) {
            int j = i + k;
            if (j < 0 || j >= n) continue;
            double w = kernel[size_t(k + r)];
            for (int s = 0; s < S; ++s) tmp[size_t(j) * S + size_t(s)] += w * src[s];
        }
    }
    for (int i = 0; i < n; ++i)
        for (int s = 0; s < S; ++s) data[size_t(i) * stride + size_t(s)] = tmp[size_t(i) * S + size_t(s)];
}
}  // namespace

PosteriorStart::PosteriorStart(const ForwardMap& f, const FitPrior& prior, const PosteriorOptions& o)
    : m_options(o) {
    if (o.samples < 1000)
        throw std::invalid_argument("posterior: samples = " + std::to_string(o.samples) + ", must be >= 1000");
    if (!(o.occlusion_min > 0 && o.occlusion_min < 1))
        throw std::invalid_argument("posterior: occlusion_min = " + std::to_string(o.occlusion_min) +
                                    " outside (0, 1)");
    if (!(o.unoccluded_fraction >= 0 && o.unoccluded_fraction < 1))
        throw std::invalid_argument("posterior: unoccluded_fraction = " + std::to_string(o.unoccluded_fraction) +
                                    " outside [0, 1)");
    if (o.chroma_cells < 2 * kPadCells + 4 || o.chroma_cells > 1024 || o.brightness_cells < 4 || o.brightness_cells > 1024)
        throw std::invalid_argument("posterior: lattice of " + std::to_string(o.chroma_cells) + " x " +
                                    std::to_string(o.brightness_cells) + " cells, needs " +
                                    std::to_string(2 * kPadCells + 4) + "..1024 x 4..1024");
    if (!(o.blur_cells >= 0 && o.blur_cells <= kPadCells))
        throw std::invalid_argument("posterior: blur_cells = " + std::to_string(o.blur_cells) + " outside [0, " +
                                    std::to_string(kPadCells) + "]");

    // Draws: uniform in the warped typical box.
    std::array<double, kParamCount> lo, hi;
    for (int d = 0; d < kParamCount; ++d) {
        Warp w = f.table().grid.axes[d].warp;
        lo[d] = std::clamp(warp_forward(w, prior.typical_min[d]), f.u_min(d), f.u_max(d));
        hi[d] = std::clamp(warp_forward(w, prior.typical_max[d]), lo[d], f.u_max(d));
    }
    size_t n = size_t(o.samples);
    std::mt19937_64 rng(o.seed);
    std::uniform_real_distribution<double> U01(0.0, 1.0);
    std::vector<WarpedParams> u(n);
    std::vector<SkinParams> p(n);
    for (size_t i = 0; i < n; ++i) {
        for (int d = 0; d < kParamCount; ++d) u[i][d] = lo[d] + (hi[d] - lo[d]) * U01(rng);
        p[i] = f.from_warped(u[i]);
    }
    std::vector<ForwardColor> col(n);
    f.colors(p.data(), n, col.data());
    std::vector<double> c1(n), c2(n), mi(n);
    double cmin[2] = {INFINITY, INFINITY}, cmax[2] = {-INFINITY, -INFINITY}, mmin = INFINITY, mmax = -INFINITY;
    for (size_t i = 0; i < n; ++i) {
        Eigen::Vector3d q = col[i].rgb_linear.cwiseMax(kLogFloor).array().log().matrix();
        c1[i] = q[0] - q[1];
        c2[i] = q[1] - q[2];
        mi[i] = q.mean();
        cmin[0] = std::min(cmin[0], c1[i]);
        cmax[0] = std::max(cmax[0], c1[i]);
        cmin[1] = std::min(cmin[1], c2[i]);
        cmax[1] = std::max(cmax[1], c2[i]);
        mmin = std::min(mmin, mi[i]);
        mmax = std::max(mmax, mi[i]);
    }
    // Sort the draws by m_i (ties by draw index, so the order is deterministic).
    {
        std::vector<size_t> order(n);
        for (size_t i = 0; i < n; ++i) order[i] = i;
        std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return mi[a] < mi[b] || (mi[a] == mi[b] && a < b); });
        auto permute = [&order](auto& v) {
            auto w = v;
            for (size_t i = 0; i < order.size(); ++i) w[i] = v[order[i]];
            v.swap(w);
        };
        permute(c1);
        permute(c2);
        permute(mi);
        permute(u);
    }
    const double ln_omin = std::log(o.occlusion_min);
    m_nc = o.chroma_cells;
    m_nm = o.brightness_cells;
    for (int a = 0; a < 2; ++a) {
        double span = std::max(cmax[a] - cmin[a], 1e-6);
        double dc = span / double(m_nc - 1 - 2 * kPadCells);
        m_c0[a] = cmin[a] - kPadCells * dc;
        m_inv_dc[a] = 1 / dc;
    }
    // Brightness levels cover every m a draw can explain: m_i + ln o, o in [occlusion_min, 1].
    double mlo = mmin + ln_omin, mhi = mmax;
    double dm = std::max(mhi - mlo, 1e-6) / double(m_nm - 3);
    m_m0 = mlo - dm;
    m_inv_dm = 1 / dm;

    std::vector<double> kernel;
    if (o.blur_cells > 0) {
        int r = int(std::ceil(3 * o.blur_cells));
        double s = 0;
        for (int k = -r; k <= r; ++k) {
            kernel.push_back(std::exp(-0.5 * k * k / (o.blur_cells * o.blur_cells)));
            s += kernel.back();
        }
        for (double& k : kernel) k /= s;
    }
    // Per-level weights: (1 - pi) o for the uniform part and pi (1 - o_min) / dm times a hat for
    // the point mass, so that summed over the levels they stand in the ratio (1 - pi) : pi.
    const double uniform_scale = 1 - o.unoccluded_fraction;
    const double point_scale = o.unoccluded_fraction * (1 - o.occlusion_min) / dm;
    const size_t level_size = size_t(m_nc) * size_t(m_nc) * kSums;
    m_sums.assign(level_size * size_t(m_nm), 0.0f);
    // Levels are independent: each thread owns whole levels, so the sums (and the lattice) do
    // not depend on the thread count.
#pragma omp parallel
    {
        std::vector<double> acc(level_size), tmp;
#pragma omp for schedule(dynamic, 1)
        for (int j = 0; j < m_nm; ++j) {
            std::fill(acc.begin(), acc.end(), 0.0);
            double mj = m_m0 + j * dm;
            // Only draws with m_i in (m_j - dm, m_j - ln o_min] reach this level (order is sorted
            // by m_i), a quarter of them on the default table.
            const size_t first = size_t(std::lower_bound(mi.begin(), mi.end(), mj - dm) - mi.begin());
            const size_t last = size_t(std::upper_bound(mi.begin(), mi.end(), mj - ln_omin) - mi.begin());
            for (size_t i = first; i < last; ++i) {
                double ln_o = mj - mi[i];
                // The o prior: (1 - pi) U[occlusion_min, 1] (density in ln o: o / (1 - o_min))
                // plus pi at o = 1 exactly, spread over the two nearest levels by a hat.
                double w_u = ln_o >= ln_omin && ln_o <= 0 ? uniform_scale * std::exp(ln_o) : 0.0;
                double w_p = point_scale > 0 && std::abs(ln_o) < dm ? point_scale * (1 - std::abs(ln_o) / dm) : 0.0;
                if (w_u == 0 && w_p == 0) continue;
                double x = (c1[i] - m_c0[0]) * m_inv_dc[0], y = (c2[i] - m_c0[1]) * m_inv_dc[1];
                int ix = std::clamp(int(x), 0, m_nc - 2), iy = std::clamp(int(y), 0, m_nc - 2);
                double fx = x - ix, fy = y - iy;
                // Weighted moments of this draw: u is the same for both parts; ln o is ln_o for the
                // uniform part and 0 for the point mass.
                double v[kSums];
                double w = w_u + w_p;
                v[0] = w;
                for (int d = 0; d < kParamCount; ++d) {
                    v[1 + d] = w * u[i][d];
                    v[1 + kFitDims + d] = w * u[i][d] * u[i][d];
                }
                v[1 + kParamCount] = w_u * ln_o;
                v[1 + kFitDims + kParamCount] = w_u * ln_o * ln_o;
                const double bw[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
                const size_t cell[4] = {size_t(ix) * m_nc + iy, size_t(ix + 1) * m_nc + iy,
                                        size_t(ix) * m_nc + iy + 1, size_t(ix + 1) * m_nc + iy + 1};
                for (int c = 0; c < 4; ++c) {
                    double* a = &acc[cell[c] * kSums];
                    for (int k = 0; k < kSums; ++k) a[k] += bw[c] * v[k];
                }
            }
            if (!kernel.empty()) {
                for (int ix = 0; ix < m_nc; ++ix)  // along c2
                    blur_line<kSums>(&acc[size_t(ix) * m_nc * kSums], m_nc, kSums, kernel, tmp);
                for (int iy = 0; iy < m_nc; ++iy)  // along c1
                    blur_line<kSums>(&acc[size_t(iy) * kSums], m_nc, size_t(m_nc) * kSums, kernel, tmp);
            }
            float* dst = &m_sums[size_t(j) * level_size];
            for (size_t k = 0; k < level_size; ++k) dst[k] = float(acc[k]);
        }
    }
}

bool PosteriorStart::estimate(const Eigen::Vector3d& rgb, FitVector& x, FitVector* sd, double* weight) const {
    if (!rgb.allFinite() || !(rgb.minCoeff() > 0)) return false;
    Eigen::Vector3d q = rgb.array().log().matrix();
    double gx = (q[0] - q[1] - m_c0[0]) * m_inv_dc[0];
    double gy = (q[1] - q[2] - m_c0[1]) * m_inv_dc[1];
    double gm = (q.mean() - m_m0) * m_inv_dm;
    if (!(gx >= 0 && gx <= m_nc - 1 && gy >= 0 && gy <= m_nc - 1 && gm >= 0 && gm <= m_nm - 1)) return false;
    int ix = std::min(int(gx), m_nc - 2), iy = std::min(int(gy), m_nc - 2), im = std::min(int(gm), m_nm - 2);
    double fx = gx - ix, fy = gy - iy, fm = gm - im;
    double s[kSums] = {};
    const size_t level_size = size_t(m_nc) * size_t(m_nc) * kSums;
    for (int c = 0; c < 8; ++c) {
        int dx = c & 1, dy = (c >> 1) & 1, dz = c >> 2;
        double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy) * (dz ? fm : 1 - fm);
        const float* a = &m_sums[size_t(im + dz) * level_size + (size_t(ix + dx) * m_nc + size_t(iy + dy)) * kSums];
        for (int k = 0; k < kSums; ++k) s[k] += w * double(a[k]);
    }
    if (weight) *weight = s[0];
    if (!(s[0] >= m_options.min_weight)) return false;
    for (int d = 0; d < kFitDims; ++d) x[d] = s[1 + d] / s[0];
    if (sd)
        for (int d = 0; d < kFitDims; ++d) (*sd)[d] = std::sqrt(std::max(s[1 + kFitDims + d] / s[0] - x[d] * x[d], 0.0));
    x[kParamCount] = std::min(x[kParamCount], 0.0);
    return true;
}

}  // namespace skinspace
