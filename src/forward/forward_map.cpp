#include "forward/forward_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "color/cielab.h"
#include "color/srgb.h"
#include "core/huge_pages.h"

namespace skinspace {

namespace {
// Node XYZ are reflectance integrals (> 0); the floor only protects ln() against a
// pathological stored 0 (a Y of 1e-12 is 1e-9 L*, invisible).
constexpr double kXyzFloor = 1e-12;
}  // namespace

ForwardMap::ForwardMap(std::shared_ptr<const SkinTable> table, ColorInterpolation interpolation)
    : m_table(std::move(table)), m_interpolation(interpolation) {
    if (!m_table) throw std::invalid_argument("ForwardMap: null table");
    const SkinTable& t = *m_table;
    size_t n = t.nodes();
    if (n == 0) throw std::invalid_argument("ForwardMap: the table has no nodes");
    for (int d = 0; d < kParamCount; ++d) {
        const Axis& a = t.grid.axes[d];
        if (a.nodes < 2)
            throw std::invalid_argument("ForwardMap: axis " + a.name + " has " +
                                        std::to_string(a.nodes) + " node(s); interpolation needs >= 2");
        m_nodes[d] = a.nodes;
        m_u_min[d] = a.u_min();
        m_u_max[d] = a.u_max();
        m_step[d] = (m_u_max[d] - m_u_min[d]) / (a.nodes - 1);
        m_inv_step[d] = 1.0 / m_step[d];
        m_min[d] = a.min;
        m_max[d] = a.max;
        m_warp[d] = a.warp;
    }
    m_stride[kParamCount - 1] = 1;
    for (int d = kParamCount - 2; d >= 0; --d) m_stride[d] = m_stride[d + 1] * size_t(m_nodes[d + 1]);
    for (int c = 0; c < 32; ++c) {
        size_t off = 0;
        for (int d = 0; d < kParamCount; ++d)
            if (c & (1 << d)) off += m_stride[d];
        m_corner_offset[c] = off;
        if (c < 16) m_corner4[c] = 4 * off;
    }
    if (t.xyz.size() != 3 * n)
        throw std::invalid_argument("ForwardMap: table xyz has " + std::to_string(t.xyz.size()) +
                                    " values, expected 3 x " + std::to_string(n));
    size_t W = t.wavelengths();
    if (!t.spectra_loaded) {
        // Colours only (skin_table.h): the spectrum paths throw (SkinTable::require_spectra).
    } else if (t.pca_components > 0) {
        size_t C = size_t(t.pca_components);
        if (t.coefficients.size() != n * C || t.basis.size() != C * W || t.mean_ln_r.size() != W)
            throw std::invalid_argument("ForwardMap: PCA arrays do not match nodes x components x wavelengths");
        m_basis_t.resize(W * C);
        for (size_t k = 0; k < C; ++k)
            for (size_t l = 0; l < W; ++l) m_basis_t[l * C + k] = t.basis[k * W + l];
    } else if (t.full_spectra.size() != n * W) {
        throw std::invalid_argument("ForwardMap: full spectra do not match nodes x wavelengths");
    }
    resize_on_huge_pages(m_color, 4 * n);  // zeros (the 4th float of each node stays 0)
    for (size_t i = 0; i < n; ++i)
        for (size_t k = 0; k < 3; ++k) {
            double v = t.xyz[3 * i + k];
            m_color[4 * i + k] = m_interpolation == ColorInterpolation::log_xyz
                                     ? float(std::log(std::max(v, kXyzFloor)))
                                     : float(v);
        }
    // The table's colours are D65 / 2-degree (skin_table.h); Lab uses the same realised white.
    m_white = srgb_white_xyz();
    m_xyz_to_rgb = xyz_to_linear_srgb_matrix();
}

WarpedParams ForwardMap::to_warped(const SkinParams& p) const {
    auto a = params_to_array(p);
    WarpedParams u;
    for (int d = 0; d < kParamCount; ++d) u[d] = warp_forward(m_table->grid.axes[d].warp, a[d]);
    return u;
}

SkinParams ForwardMap::from_warped(const WarpedParams& u) const {
    std::array<double, kParamCount> a;
    for (int d = 0; d < kParamCount; ++d) a[d] = warp_inverse(m_table->grid.axes[d].warp, u[d]);
    return array_to_params(a);
}

bool ForwardMap::clamp_warped(WarpedParams& u) const {
    bool changed = false;
    for (int d = 0; d < kParamCount; ++d) {
        double v = u[d];
        if (!std::isfinite(v)) {
            // +Inf is "beyond the maximum"; NaN has no side, so it takes the minimum.
            v = v > 0 ? m_u_max[d] : m_u_min[d];
        }
        double c = std::clamp(v, m_u_min[d], m_u_max[d]);
        if (!(c == u[d])) changed = true;
        u[d] = c;
    }
    return changed;
}

ForwardMap::Cell ForwardMap::locate(const WarpedParams& u) const {
    Cell c;
    for (int d = 0; d < kParamCount; ++d) {
        double t = (u[d] - m_u_min[d]) / m_step[d];
        int i = int(std::floor(t));
        i = std::clamp(i, 0, m_nodes[d] - 2);
        c.f[d] = std::clamp(t - i, 0.0, 1.0);
        c.base += size_t(i) * m_stride[d];
    }
    return c;
}

Eigen::Vector3d ForwardMap::xyz_warped(const WarpedParams& u_in,
                                       Eigen::Matrix<double, 3, kParamCount>* jac) const {
    WarpedParams u = u_in;
    clamp_warped(u);
    Cell cell = locate(u);
    // Collapse the 32 corners one axis at a time (axis d = bit d of the corner index): each
    // pass lerps pairs along its axis, keeps their difference as the derivative along it and
    // lerps the derivatives of the axes already collapsed. 57 lerps of 3 values with the
    // Jacobian instead of 32 x 5 products per corner (the LM fit's inner loop).
    double V[32][3];
    double D[kParamCount][16][3];
    const float* base = &m_color[4 * cell.base];
    for (int c = 0; c < 32; ++c) {
        const float* node = base + 4 * m_corner_offset[c];
        for (int k = 0; k < 3; ++k) V[c][k] = node[k];
    }
    int n = 32;
    for (int d = 0; d < kParamCount; ++d) {
        const double f = cell.f[d];
        n /= 2;
        for (int i = 0; i < n; ++i) {
            for (int k = 0; k < 3; ++k) {
                const double lo = V[2 * i][k], diff = V[2 * i + 1][k] - lo;
                V[i][k] = lo + f * diff;
                if (jac) D[d][i][k] = diff;
            }
            if (jac)
                for (int p = 0; p < d; ++p)
                    for (int k = 0; k < 3; ++k) {
                        const double lo = D[p][2 * i][k];
                        D[p][i][k] = lo + f * (D[p][2 * i + 1][k] - lo);
                    }
        }
    }
    const double* v = V[0];
    Eigen::Vector3d xyz(v[0], v[1], v[2]);
    if (m_interpolation == ColorInterpolation::log_xyz) xyz = xyz.array().exp();
    if (jac) {
        for (int d = 0; d < kParamCount; ++d)
            for (int k = 0; k < 3; ++k) {
                double g = D[d][0][k] / m_step[d];
                (*jac)(k, d) = m_interpolation == ColorInterpolation::log_xyz ? g * xyz[k] : g;
            }
    }
    return xyz;
}

ForwardColor ForwardMap::color(const SkinParams& p) const {
    WarpedParams u = to_warped(p);
    ForwardColor out;
    out.clamped = clamp_warped(u);
    out.xyz = xyz_warped(u);
    out.rgb_linear = xyz_to_linear_srgb(out.xyz);
    out.lab = xyz_to_lab(out.xyz, m_white);
    return out;
}

void ForwardMap::spectrum_coefficients(const Cell& cell, double* coef) const {
    const SkinTable& t = *m_table;
    size_t C = size_t(t.pca_components);
    std::fill(coef, coef + C, 0.0);
    for (int c = 0; c < 32; ++c) {
        double w = 1;
        for (int d = 0; d < kParamCount; ++d) w *= (c >> d & 1) ? cell.f[d] : 1.0 - cell.f[d];
        const float* node = &t.coefficients[(cell.base + m_corner_offset[c]) * C];
        for (size_t k = 0; k < C; ++k) coef[k] += w * node[k];
    }
}

bool ForwardMap::spectrum(const SkinParams& p, double* out) const {
    const SkinTable& t = *m_table;
    t.require_spectra("ForwardMap::spectrum");
    WarpedParams u = to_warped(p);
    bool clamped = clamp_warped(u);
    Cell cell = locate(u);
    size_t W = t.wavelengths();
    if (t.pca_components > 0) {
        size_t C = size_t(t.pca_components);
        double coef[64];
        std::vector<double> big;
        double* cf = coef;
        if (C > 64) {
            big.resize(C);
            cf = big.data();
        }
        spectrum_coefficients(cell, cf);
        for (size_t l = 0; l < W; ++l) {
            const float* b = &m_basis_t[l * C];
            double s = t.mean_ln_r[l];
            for (size_t k = 0; k < C; ++k) s += cf[k] * b[k];
            out[l] = std::exp(s);
        }
    } else {
        std::fill(out, out + W, 0.0);
        for (int c = 0; c < 32; ++c) {
            double w = 1;
            for (int d = 0; d < kParamCount; ++d) w *= (c >> d & 1) ? cell.f[d] : 1.0 - cell.f[d];
            if (w == 0) continue;
            const float* s = &t.full_spectra[(cell.base + m_corner_offset[c]) * W];
            for (size_t l = 0; l < W; ++l) out[l] += w * std::log(std::max(double(s[l]), kXyzFloor));
        }
        for (size_t l = 0; l < W; ++l) out[l] = std::exp(out[l]);
    }
    return clamped;
}

std::vector<double> ForwardMap::spectrum(const SkinParams& p) const {
    std::vector<double> s(m_table->wavelengths());
    spectrum(p, s.data());
    return s;
}

Eigen::Vector3d ForwardMap::xyz_with(const SkinParams& p, const ColorMatcher& matcher) const {
    return matcher.xyz(spectrum(p));
}

}  // namespace skinspace
