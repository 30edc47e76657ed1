// ForwardMap batch path: colors() and spectra(). Same interpolation as forward_map.cpp (5-D
// multilinear in the warped axes), organised for throughput:
//   * colours go through in blocks of kColorBlock items: clamp, warp (a division-free cube
//     root), cell and fractions for the whole block in SIMD; then per item the 32 corners as 8
//     pairs of adjacent thickness nodes (m_color is N x 4 floats, so a pair is 8 contiguous
//     floats) and 16 nested lerps; then exp and CIELAB for the block in SIMD;
//   * spectra: per item 32 corner weights, the PCA coefficients accumulated in float, then
//     mean + coefficients . basis over all wavelengths and a vectorised float exp, written
//     straight into the caller's row.
// The two inner kernels are compiled for AVX2 as well as the SSE2 baseline (SKINSPACE_SIMD_CLONES).
// Float throughout the interpolation: node data are stored as float already, and the nested
// lerps and the 20-term sums keep the error near 1e-6 relative (1e-5 is held against the double
// reference path in tests/forward/forward_batch_test.cpp and forward_batch_slowtest.cpp).
//
// No -ffast-math here: the floor in colors_block relies on IEEE rounding of (t + 1.5 2^52).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/fast_math.h"
#include "forward/forward_map.h"

namespace skinspace {

namespace {
// CIELAB f(t) as in color/cielab.cpp (CIE 15:2004 8.2.1), with the cube root replaced.
constexpr double kLabDelta = 6.0 / 29.0;
constexpr double kLabEps = kLabDelta * kLabDelta * kLabDelta;

constexpr double kLabSlope = 1.0 / (3.0 * kLabDelta * kLabDelta);

constexpr double SkinParams::*kFields[kParamCount] = {
    &SkinParams::melanin, &SkinParams::eumelanin_ratio, &SkinParams::blood,
    &SkinParams::oxygenation, &SkinParams::thickness_um};

// u = warp(v) in place for one block of clamped values.
void warp_block(Warp w, double* v) {
    Eigen::Map<Eigen::Array<double, ForwardMap::kColorBlock, 1>> block(v);
    switch (w) {
        case Warp::linear: return;
        // Eigen's packet sqrt: std::sqrt in a loop keeps its errno branch and stays scalar.
        case Warp::sqrt: block = block.sqrt(); return;
        case Warp::quartic_root: block = block.sqrt().sqrt(); return;
        case Warp::cbrt: {
            bool all_in = true;
#pragma omp simd reduction(&& : all_in)
            for (int i = 0; i < ForwardMap::kColorBlock; ++i) all_in = all_in && v[i] >= 1e-30 && v[i] <= 1e30;
            if (all_in) {
#pragma omp simd
                for (int i = 0; i < ForwardMap::kColorBlock; ++i) v[i] = fast::cbrt_fast(v[i]);
            } else {
                for (int i = 0; i < ForwardMap::kColorBlock; ++i) v[i] = std::cbrt(v[i]);
            }
            return;
        }
    }
}

// One spectrum from its 32 corners: coef = sum_k w[k] nodes[k] (C floats), then
// R = exp(mean + coef . basis) on W wavelengths, accumulated in `out` (L1-resident: W floats).
SKINSPACE_SIMD_CLONES
void pca_spectrum(const float* const* nodes, const float* w, size_t C, const float* mean,
                  const float* basis, size_t W, float* out) {
    float coef_small[64];
    std::vector<float> coef_big;
    float* coef = coef_small;
    if (C > 64) {
        coef_big.resize(C);
        coef = coef_big.data();
    }
    std::fill(coef, coef + C, 0.0f);
    for (int k = 0; k < 32; ++k) {
        const float* node = nodes[k];
        const float wk = w[k];
        for (size_t j = 0; j < C; ++j) coef[j] += wk * node[j];
    }
    for (size_t l = 0; l < W; ++l) out[l] = mean[l];
    for (size_t j = 0; j < C; ++j) {
        const float cj = coef[j];
        const float* b = basis + j * W;
        for (size_t l = 0; l < W; ++l) out[l] += cj * b[l];
    }
    for (size_t l = 0; l < W; ++l) out[l] = fast::exp_f(out[l]);
}

// GCC / Clang vector extensions: explicit SIMD without intrinsics (a 32-byte type is two SSE
// operations in the baseline clone, one AVX operation in the x86-64-v3 one).
typedef float V8 __attribute__((vector_size(32)));
typedef double V2d __attribute__((vector_size(16)));
typedef int64_t V2l __attribute__((vector_size(16)));
typedef float V2f __attribute__((vector_size(8)));
inline V2d splat(double x) { return V2d{x, x}; }

// The 5-D multilinear interpolation of ln XYZ for n <= kColorBlock items. color4: N x 4 floats
// (ln X, ln Y, ln Z, 0); corner4[j]: float offset of corner j (axes 0..3, bit d = axis d upper)
// from the item's base node; node[i]: base node; f[d][i]: fraction along axis d. Axis 4
// (thickness) has stride 1, so a corner's lower and upper thickness nodes are one contiguous
// 8-float vector: 15 lerps of 8 floats over axes 3, 2, 1, 0, then one between its two halves.
SKINSPACE_SIMD_CLONES
void lerp_corners(const float* color4, const size_t* corner4, const size_t* node,
                  const float (*f)[ForwardMap::kColorBlock], int n,
                  float (*out)[ForwardMap::kColorBlock]) {
    for (int i = 0; i < n; ++i) {
        const float* b = color4 + 4 * node[i];
        V8 w[8];
        const float f3 = f[3][i];
        for (int j = 0; j < 8; ++j) {
            V8 lo, hi;
            std::memcpy(&lo, b + corner4[j], sizeof lo);
            std::memcpy(&hi, b + corner4[j + 8], sizeof hi);
            w[j] = lo + f3 * (hi - lo);
        }
        const float f2 = f[2][i], f1 = f[1][i], f0 = f[0][i];
        for (int j = 0; j < 4; ++j) w[j] += f2 * (w[j + 4] - w[j]);
        for (int j = 0; j < 2; ++j) w[j] += f1 * (w[j + 2] - w[j]);
        const V8 r = w[0] + f0 * (w[1] - w[0]);
        const float f4 = f[4][i];
        for (int k = 0; k < 3; ++k) out[k][i] = r[k] + f4 * (r[k + 4] - r[k]);
    }
}
// exp (for ln XYZ), linear sRGB and CIELAB of n <= kColorBlock interpolated colours c3[k][i].
SKINSPACE_SIMD_CLONES
void color_outputs(const float (*c3)[ForwardMap::kColorBlock], int n, bool log_xyz,
                   const Eigen::Vector3d& white, const Eigen::Matrix3d& xyz_to_rgb,
                   const bool* clamped, ForwardColor* out) {
    constexpr int kColorBlock = ForwardMap::kColorBlock;
    alignas(64) double xyz[3][kColorBlock], lab_f3[3][kColorBlock];
    for (int k = 0; k < 3; ++k) {
        if (log_xyz) {
#pragma omp simd
            for (int i = 0; i < kColorBlock; ++i) xyz[k][i] = double(fast::exp_f(c3[k][i]));
        } else {
#pragma omp simd
            for (int i = 0; i < kColorBlock; ++i) xyz[k][i] = double(c3[k][i]);
        }
        const double inv_white = 1.0 / white[k];
#pragma omp simd
        for (int i = 0; i < kColorBlock; ++i) {
            // Both branches of f(t), then an arithmetic select (a ?: keeps the loop scalar). The
            // root's argument is kept a normal float (t is a colour over its white: |t| ~ 1).
            const double t = xyz[k][i] * inv_white;
            const double root = fast::cbrt_fast(std::abs(t) + 1e-30);
            const double lin = t * kLabSlope + 4.0 / 29.0;
            lab_f3[k][i] = lin + double(t > kLabEps) * (root - lin);
        }
    }
    for (int i = 0; i < n; ++i) {
        ForwardColor& o = out[i];
        o.xyz = Eigen::Vector3d(xyz[0][i], xyz[1][i], xyz[2][i]);
        o.rgb_linear = xyz_to_rgb * o.xyz;
        const double fx = lab_f3[0][i], fy = lab_f3[1][i], fz = lab_f3[2][i];
        o.lab = Eigen::Vector3d(116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz));
        o.clamped = clamped[i];
    }
}
}  // namespace

ForwardMap::FastCell ForwardMap::locate_fast(const SkinParams& p) const {
    const double a[kParamCount] = {p.melanin, p.eumelanin_ratio, p.blood, p.oxygenation,
                                   p.thickness_um};
    FastCell c;
    for (int d = 0; d < kParamCount; ++d) {
        const double v = a[d];
        // Clamp in value space (the warps are monotonic): NaN fails both tests and takes the
        // minimum, +Inf the maximum, as clamp_warped does in u.
        const double vc = v >= m_min[d] ? (v <= m_max[d] ? v : m_max[d]) : m_min[d];
        c.clamped |= !(vc == v);
        double u = vc;
        switch (m_warp[d]) {
            case Warp::linear: break;
            case Warp::sqrt: u = std::sqrt(vc); break;
            case Warp::cbrt: u = fast::cbrt_d(vc); break;
            case Warp::quartic_root: u = std::sqrt(std::sqrt(vc)); break;
        }
        const double t = (u - m_u_min[d]) * m_inv_step[d];
        // t >= 0 up to rounding, where truncation is floor; a rounded -0.x gives cell 0, f = 0.
        const int i = std::min(std::max(int(t), 0), m_nodes[d] - 2);
        c.f[d] = float(std::min(std::max(t - i, 0.0), 1.0));
        c.base += size_t(i) * m_stride[d];
    }
    return c;
}

SKINSPACE_SIMD_CLONES
void ForwardMap::colors_block(const SkinParams* p, int n, ForwardColor* out) const {
    // Stage 1, vectorised over the block: clamp, warp, cell index and fractions per axis.
    alignas(64) double v[kColorBlock];
    alignas(64) float f[kParamCount][kColorBlock];
    alignas(64) double base[kColorBlock] = {};  // node index, exact in double
    V2l clamped[kColorBlock / 2] = {};          // -1 where some axis was clamped
    for (int d = 0; d < kParamCount; ++d) {
        for (int i = 0; i < n; ++i) v[i] = p[i].*kFields[d];
        for (int i = n; i < kColorBlock; ++i) v[i] = m_min[d];
        const V2d lo = splat(m_min[d]), hi = splat(m_max[d]);
        for (int q = 0; q < kColorBlock / 2; ++q) {
            // Clamp in value space (the warps are monotonic): NaN fails `x > lo` and takes the
            // minimum, +Inf the maximum, as clamp_warped does in u.
            V2d x;
            std::memcpy(&x, v + 2 * q, sizeof x);
            V2d c = x > lo ? x : lo;
            c = c < hi ? c : hi;
            clamped[q] |= (c != x);
            std::memcpy(v + 2 * q, &c, sizeof c);
        }
        warp_block(m_warp[d], v);
        const V2d u0 = splat(m_u_min[d]), inv = splat(m_inv_step[d]);
        const V2d k_max = splat(double(m_nodes[d] - 2)), stride = splat(double(m_stride[d]));
        const V2d zero = splat(0.0), one = splat(1.0), round = splat(0x1.8p52);
        for (int q = 0; q < kColorBlock / 2; ++q) {
            V2d u;
            std::memcpy(&u, v + 2 * q, sizeof u);
            const V2d t = (u - u0) * inv;
            // floor(t) without SSE4.1: round to nearest by adding and subtracting 1.5 2^52
            // (|t| < 2^51; default rounding mode), then step down where that rounded up.
            V2d k = (t + round) - round;
            k = k > t ? k - one : k;
            k = k > zero ? k : zero;  // t >= 0 up to rounding: cell 0 ...
            k = k < k_max ? k : k_max;  // ... and u_max lies in the last cell, f = 1
            V2d fr = t - k;
            fr = fr > zero ? fr : zero;
            fr = fr < one ? fr : one;
            const V2f ff = __builtin_convertvector(fr, V2f);
            std::memcpy(&f[d][2 * q], &ff, sizeof ff);
            V2d b;
            std::memcpy(&b, base + 2 * q, sizeof b);
            b += k * stride;
            std::memcpy(base + 2 * q, &b, sizeof b);
        }
    }
    // Stage 2, per item: the 5-D lerp.
    alignas(64) float c3[3][kColorBlock] = {};  // zeros past n: finite exp inputs
    size_t node[kColorBlock];
    for (int i = 0; i < n; ++i) node[i] = size_t(base[i]);
    lerp_corners(m_color.data(), m_corner4.data(), node, f, n, c3);
    // Stage 3, vectorised: exp, linear sRGB, CIELAB.
    bool any_clamped[kColorBlock];
    for (int i = 0; i < n; ++i) any_clamped[i] = clamped[i / 2][i % 2] != 0;
    color_outputs(c3, n, m_interpolation == ColorInterpolation::log_xyz, m_white, m_xyz_to_rgb,
                  any_clamped, out);
}

bool ForwardMap::spectrum_fast(const SkinParams& p, float* out) const {
    const SkinTable& t = *m_table;
    const FastCell c = locate_fast(p);
    float w[32];
    w[0] = 1.0f;
    for (int d = 0; d < kParamCount; ++d) {  // bit d of the corner index = axis d upper
        const int n = 1 << d;
        for (int j = 0; j < n; ++j) {
            w[j + n] = w[j] * c.f[d];
            w[j] *= 1.0f - c.f[d];
        }
    }
    const float* nodes[32];
    const size_t C = size_t(t.pca_components);
    for (int k = 0; k < 32; ++k) nodes[k] = &t.coefficients[(c.base + m_corner_offset[size_t(k)]) * C];
    pca_spectrum(nodes, w, C, t.mean_ln_r.data(), t.basis.data(), t.wavelengths(), out);
    return c.clamped;
}

void ForwardMap::colors(const SkinParams* p, size_t n, ForwardColor* out) const {
    const long blocks = long((n + kColorBlock - 1) / kColorBlock);
#pragma omp parallel for schedule(static)
    for (long b = 0; b < blocks; ++b) {
        const size_t i0 = size_t(b) * kColorBlock;
        colors_block(p + i0, int(std::min<size_t>(kColorBlock, n - i0)), out + i0);
    }
}

void ForwardMap::spectra(const SkinParams* p, size_t n, float* out, bool* clamped) const {
    m_table->require_spectra("ForwardMap::spectra");  // here: a throw inside the loops would terminate
    const size_t W = m_table->wavelengths();
    if (m_table->pca_components > 0) {
#pragma omp parallel for schedule(static)
        for (long i = 0; i < long(n); ++i) {
            const bool c = spectrum_fast(p[i], out + size_t(i) * W);
            if (clamped) clamped[i] = c;
        }
        return;
    }
    // Tables stored in full: the reference path (32 x W logs per item; rare, small tables).
#pragma omp parallel
    {
        std::vector<double> s(W);
#pragma omp for schedule(static)
        for (long i = 0; i < long(n); ++i) {
            const bool c = spectrum(p[i], s.data());
            if (clamped) clamped[i] = c;
            for (size_t l = 0; l < W; ++l) out[size_t(i) * W + l] = float(s[l]);
        }
    }
}

}  // namespace skinspace
