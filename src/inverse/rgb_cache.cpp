// RgbCache lookups: trilinear interpolation (scalar and the vectorised batch) and the full
// InverseResult with optional refinement. Build: rgb_cache_build.cpp; file: rgb_cache_file.cpp.
#include "inverse/rgb_cache.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "core/fast_math.h"
#include "color/srgb.h"

namespace skinspace {

CacheRefine parse_cache_refine(const std::string& name, const std::string& what) {
    if (name == "never") return CacheRefine::never;
    if (name == "untrusted") return CacheRefine::untrusted;
    if (name == "always") return CacheRefine::always;
    throw std::invalid_argument(what + " '" + name + "' is not one of: never, untrusted, always");
}

std::string cache_path_for(const std::string& table_path) { return table_path + ".cache"; }

bool family_start(const FitVector corners[8], const bool valid[8], const float w[8], const FitVector& span,
                  FitVector& start) {
    int heaviest = -1;
    for (int c = 0; c < 8; ++c)
        if (valid[c] && (heaviest < 0 || w[c] > w[heaviest])) heaviest = c;
    if (heaviest < 0) return false;
    FitVector sum = FitVector::Zero();
    double total = 0;
    for (int c = 0; c < 8; ++c) {
        if (!valid[c]) continue;
        const double d = ((corners[c] - corners[heaviest]).cwiseAbs().cwiseQuotient(span)).maxCoeff();
        if (!(d <= kFamilySpan)) continue;
        sum += double(w[c]) * corners[c];
        total += double(w[c]);
    }
    // The heaviest corner is always in (d = 0); with its weight 0 (a colour exactly on another
    // corner's faces) the sum is empty: take that corner.
    start = total > 0 ? FitVector(sum / total) : corners[heaviest];
    return true;
}

void RgbCache::init_derived() {
    for (int k = 0; k < 3; ++k) {
        m_minf[k] = float(m_min[k]);
        m_inv_stepf[k] = float(1.0 / m_step[k]);
    }
    const size_t n = size_t(m_n);
    for (int c = 0; c < 8; ++c) m_corner[c] = (((c >> 2) & 1) * n * n + ((c >> 1) & 1) * n + (c & 1)) * Slot::stride;
}

size_t RgbCache::solved_points() const {
    size_t s = 0;
    for (size_t i = 0; i < points(); ++i) s += m_x[i * Slot::stride + Slot::valid] > 0;
    return s;
}

bool RgbCache::interpolate(const float rgb[3], float acc[Slot::stride], float w[8], size_t& base, bool clamp) const {
    const float r = rgb[0], g = rgb[1], b = rgb[2];
    if (!(r > 0 && g > 0 && b > 0)) return false;  // also NaN
    if (clamp && !(r < 1e30f && g < 1e30f && b < 1e30f)) return false;  // also Inf
    const float lr = std::log(r), lg = std::log(g), lb = std::log(b);
    const float q[3] = {(lr + lg + lb) * (1.0f / 3.0f), lr - lg, lg - lb};
    const float top = float(m_n - 1);
    size_t idx[3];
    float f[3];
    for (int k = 0; k < 3; ++k) {
        float t = (q[k] - m_minf[k]) * m_inv_stepf[k];
        if (clamp) t = std::clamp(t, 0.0f, top);
        if (!(t >= 0 && t <= top)) return false;  // also Inf
        int i = std::min(int(t), m_n - 2);
        idx[k] = size_t(i);
        f[k] = t - float(i);
    }
    const size_t n = size_t(m_n);
    base = (idx[0] * n + idx[1]) * n + idx[2];
    const float* x = &m_x[base * Slot::stride];
    for (int k = 0; k < Slot::stride; ++k) acc[k] = 0;
    for (int c = 0; c < 8; ++c) {
        w[c] = ((c & 4) ? f[0] : 1 - f[0]) * ((c & 2) ? f[1] : 1 - f[1]) * ((c & 1) ? f[2] : 1 - f[2]);
        const float* xc = x + m_corner[c];
        for (int k = 0; k < Slot::stride; ++k) acc[k] += w[c] * xc[k];
    }
    return acc[Slot::valid] > 0;
}

bool RgbCache::lookup(const float rgb[3], FitVector& x, bool* edge) const {
    float acc[Slot::stride], w[8];
    size_t base;
    if (!interpolate(rgb, acc, w, base)) return false;
    const float inv = 1.0f / acc[Slot::valid];
    for (int k = 0; k < kFitDims; ++k) x[k] = double(acc[k] * inv);
    if (edge) *edge = acc[Slot::valid] < 0.9999f;
    return true;
}

void RgbCache::interpolate_uncertainty(size_t base, const float w[8], float inv, float out[kFitDims]) const {
    float a[kFitDims] = {};
    for (int c = 0; c < 8; ++c) {
        const size_t pnt = base + m_corner[c] / Slot::stride;
        if (!(m_x[pnt * Slot::stride + Slot::valid] > 0)) continue;  // unsolved: not in the renormalised weight
        const float* ac = &m_aux[pnt * AuxSlot::stride + AuxSlot::uncertainty];
        for (int k = 0; k < kFitDims; ++k) a[k] += w[c] * ac[k];
    }
    for (int k = 0; k < kFitDims; ++k) out[k] = a[k] * inv;
}

bool RgbCache::lookup_uncertainty(const float rgb[3], float out[kFitDims]) const {
    float acc[Slot::stride], w[8];
    size_t base = 0;
    if (!interpolate(rgb, acc, w, base)) return false;
    interpolate_uncertainty(base, w, 1.0f / acc[Slot::valid], out);
    return true;
}

void RgbCache::lookup_batch(const float* rgb, size_t n, CacheSample* out, float* uncertainty) const {
    // Blocks of kBlock colours: (1) lattice coordinates, vectorised (ln_f); (2) the 8-corner
    // gather, scalar; (3) natural parameters and occlusion.
    constexpr long kBlock = 256;
    const long blocks = (long(n) + kBlock - 1) / kBlock;
    const int32_t itop = fast::bits_of(float(m_n - 1));
    const int32_t kTiny = fast::bits_of(1e-30f), kHuge = fast::bits_of(1e30f);
    const int imax = m_n - 2;
#pragma omp parallel for schedule(static)
    for (long blk = 0; blk < blocks; ++blk) {
        const long i0 = blk * kBlock, m = std::min<long>(kBlock, long(n) - i0);
        alignas(32) float f0[kBlock], f1[kBlock], f2[kBlock];
        alignas(32) int32_t cell[kBlock];
        alignas(32) float rr[kBlock], gg[kBlock], bb[kBlock];
        const float* in = rgb + 3 * i0;
        for (long j = 0; j < m; ++j) {
            rr[j] = in[3 * j];
            gg[j] = in[3 * j + 1];
            bb[j] = in[3 * j + 2];
        }
#pragma omp simd
        for (long j = 0; j < m; ++j) {
            const float r = rr[j], g = gg[j], b = bb[j];
            // In range (also rejects NaN, Inf, zero, negatives and denormals), and inside the
            // lattice, by integer compares of the float bits (monotonic for floats >= +0, and a
            // negative float or NaN falls outside): GCC keeps float compares and ?: as branches
            // under -ftrapping-math, so this keeps the loop branch-free and vectorised.
            const int32_t ir = fast::bits_of(r), ig = fast::bits_of(g), ib = fast::bits_of(b);
            const int32_t okb = int32_t(ir > kTiny) & int32_t(ir < kHuge) & int32_t(ig > kTiny) & int32_t(ig < kHuge) &
                                int32_t(ib > kTiny) & int32_t(ib < kHuge);
            const float lr = fast::ln_f(fast::select_f(okb, r, 1.0f)), lg = fast::ln_f(fast::select_f(okb, g, 1.0f)),
                        lb = fast::ln_f(fast::select_f(okb, b, 1.0f));
            const float t0 = ((lr + lg + lb) * (1.0f / 3.0f) - m_minf[0]) * m_inv_stepf[0];
            const float t1 = (lr - lg - m_minf[1]) * m_inv_stepf[1];
            const float t2 = (lg - lb - m_minf[2]) * m_inv_stepf[2];
            const int32_t b0 = fast::bits_of(t0), b1 = fast::bits_of(t1), b2 = fast::bits_of(t2);
            const int32_t inside = okb & int32_t(b0 >= 0) & int32_t(b0 <= itop) & int32_t(b1 >= 0) &
                                   int32_t(b1 <= itop) & int32_t(b2 >= 0) & int32_t(b2 <= itop);
            const float in_f = float(inside);
            // t is finite here (a rejected colour went through ln 1 = 0).
            const float s0 = t0 * in_f, s1 = t1 * in_f, s2 = t2 * in_f;
            int a0 = int(s0), a1 = int(s1), a2 = int(s2);
            a0 = a0 < imax ? a0 : imax;
            a1 = a1 < imax ? a1 : imax;
            a2 = a2 < imax ? a2 : imax;
            f0[j] = s0 - float(a0);
            f1[j] = s1 - float(a1);
            f2[j] = s2 - float(a2);
            const int32_t idx = int32_t((a0 * m_n + a1) * m_n + a2);
            cell[j] = (idx + 1) * inside - 1;
        }
        for (long j = 0; j < m; ++j) {
            CacheSample& s = out[i0 + j];
            float* unc = uncertainty ? uncertainty + size_t(i0 + j) * kFitDims : nullptr;
            if (cell[j] < 0) {
                for (float& p : s.params) p = NAN;
                s.occlusion = NAN;
                s.flags = 0;
                if (unc) std::fill(unc, unc + kFitDims, NAN);
                continue;
            }
            const size_t base = size_t(cell[j]);
            const float* x = &m_x[base * Slot::stride];
            const float g0[2] = {1 - f0[j], f0[j]}, g1[2] = {1 - f1[j], f1[j]}, g2[2] = {1 - f2[j], f2[j]};
            Eigen::Array<float, Slot::stride, 1> acc = Eigen::Array<float, Slot::stride, 1>::Zero();
            for (int c = 0; c < 8; ++c) {
                const float w = g0[c >> 2] * g1[(c >> 1) & 1] * g2[c & 1];
                acc += w * Eigen::Map<const Eigen::Array<float, Slot::stride, 1>>(x + m_corner[c]);
            }
            if (!(acc[Slot::valid] > 0)) {
                for (float& p : s.params) p = NAN;
                s.occlusion = NAN;
                s.flags = 0;
                if (unc) std::fill(unc, unc + kFitDims, NAN);
                continue;
            }
            const float inv = 1.0f / acc[Slot::valid];
            if (unc) {
                float w[8];
                for (int c = 0; c < 8; ++c) w[c] = g0[c >> 2] * g1[(c >> 1) & 1] * g2[c & 1];
                interpolate_uncertainty(base, w, inv, unc);
            }
            for (int d = 0; d < kParamCount; ++d) s.params[d] = warp_inverse_f(m_warp[d], acc[d] * inv);
            s.occlusion = fast::exp_f(acc[Slot::ln_o] * inv);
            s.flags = uint8_t(kCacheHit | (acc[Slot::valid] < 0.9999f ? kCacheEdge : 0) | (x[Slot::trusted] > 0 ? kCacheTrusted : 0));
        }
    }
}

InverseResult RgbCache::invert(const InverseMap& inverse, const Eigen::Vector3d& rgb, CacheRefine mode,
                               bool fallback) const {
    const float q[3] = {float(rgb[0]), float(rgb[1]), float(rgb[2])};
    float acc[Slot::stride], w[8];
    size_t base = 0;
    bool outside = false;  // valid, outside the lattice: off the gamut, read at the box (header)
    if (!rgb.allFinite() || !interpolate(q, acc, w, base)) {
        outside = rgb.allFinite() && interpolate(q, acc, w, base, true);
        if (!outside) {
            if (fallback) return inverse.invert(rgb);
            InverseResult r;
            r.params = array_to_params(inverse.options().prior.center_value);
            return r;
        }
    }
    const ForwardMap& forward = inverse.forward();
    const float inv = 1.0f / acc[Slot::valid];
    FitVector x0;
    for (int k = 0; k < kFitDims; ++k) x0[k] = double(acc[k] * inv);
    // The interpolated solution as it stands, with its true residual.
    auto as_is = [&] {
        InverseResult a;
        WarpedParams u;
        for (int d = 0; d < kParamCount; ++d) u[d] = x0[d];
        a.params = forward.from_warped(u);
        a.occlusion = std::exp(x0[kParamCount]);
        const Eigen::Vector3d lab_target = xyz_to_lab(linear_srgb_to_xyz(rgb), forward.white_xyz());
        const Eigen::Vector3d lab = xyz_to_lab(a.occlusion * forward.xyz_warped(u), forward.white_xyz());
        set_residual(a, ciede2000(lab, lab_target), rgb.minCoeff() > 0, inverse.options().in_gamut_de00);
        return a;
    };
    InverseResult r;
    const bool refine = mode == CacheRefine::always || (mode == CacheRefine::untrusted && (outside || !(m_x[base * Slot::stride + Slot::trusted] > 0)));
    if (refine && outside) {
        // Its projection: the fit from the box's solution, or that solution when closer in
        // CIEDE2000 (the fit's cost is CIELAB distance plus the scaled prior). No retries:
        // they serve colours inside the gamut.
        r = inverse.invert_from(rgb, x0);
        if (InverseResult a = as_is(); a.residual_de00 < r.residual_de00) r = a;
    } else if (refine) {
        FitVector corners[8], start = x0, span;
        bool valid[8];
        for (int c = 0; c < 8; ++c) {
            const float* xc = &m_x[base * Slot::stride + m_corner[c]];
            valid[c] = xc[Slot::valid] > 0;
            for (int k = 0; k < kFitDims; ++k) corners[c][k] = double(xc[k]);
        }
        for (int d = 0; d < kParamCount; ++d) span[d] = forward.u_max(d) - forward.u_min(d);
        span[kParamCount] = 1;
        family_start(corners, valid, w, span, start);  // true: interpolate() found a solved corner
        r = inverse.invert_near(rgb, start, kNearWeight);
        // The start can still sit between two solution basins (see the header) and the
        // fit then stalls on a poor match; retry from the nearest solved corner, then by the
        // full FLANN path, keeping the best match. Only the few colours above kRefineAboveDe00 pay.
        // Where every corner's fit is itself out of gamut, the colour lies off the gamut and the
        // fit's residual is the distance to it (its projection), not a stalled start: no retry.
        float corner_min = INFINITY;
        for (int c = 0; c < 8; ++c)
            if (m_x[base * Slot::stride + m_corner[c] + Slot::valid] > 0)
                corner_min = std::min(corner_min, m_aux[(base + m_corner[c] / Slot::stride) * AuxSlot::stride + AuxSlot::residual]);
        const bool off_gamut = !(corner_min < float(m_in_gamut_de00));
        if (r.residual_de00 > kRefineAboveDe00 && !off_gamut) {
            int best = -1;
            for (int c = 0; c < 8; ++c)
                if (m_x[base * Slot::stride + m_corner[c] + Slot::valid] > 0 && (best < 0 || w[c] > w[best])) best = c;
            const float* xc = &m_x[base * Slot::stride + m_corner[best]];
            FitVector x1;
            for (int k = 0; k < kFitDims; ++k) x1[k] = double(xc[k]);
            InverseResult r1 = inverse.invert_near(rgb, x1, kNearWeight);
            if (r1.residual_de00 < r.residual_de00) r = r1;
        }
        if (r.residual_de00 > kRefineAboveDe00 && fallback && !off_gamut) {
            InverseResult r2 = inverse.invert(rgb);
            if (r2.residual_de00 < r.residual_de00) return r2;
        }
    } else {
        r = as_is();
    }
    // Uncertainties: interpolated over the same solved corners.
    float a[kFitDims];
    interpolate_uncertainty(base, w, inv, a);
    for (int d = 0; d < kParamCount; ++d) r.uncertainty[d] = a[d];
    r.occlusion_uncertainty = a[kParamCount];
    return r;
}

void RgbCache::invert_batch(const InverseMap& inverse, const float* rgb, size_t n, InverseResult* out,
                            CacheRefine mode, bool fallback) const {
    if (n > 1 && mode != CacheRefine::never) inverse.warm_up();  // before the parallel loop (inverse_map.h)
#pragma omp parallel for schedule(dynamic, 256)
    for (long i = 0; i < long(n); ++i)
        out[i] = invert(inverse, Eigen::Vector3d(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]), mode, fallback);
}

}  // namespace skinspace
