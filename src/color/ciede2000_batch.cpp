#include "color/ciede2000_batch.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/fast_math.h"

// This file is compiled with -fno-math-errno (CMakeLists.txt): std::sqrt keeps an errno branch
// otherwise, which keeps the loops scalar. Nothing here reads errno.

namespace skinspace {
namespace {

using fast::select_f;

// The loops vectorise only if the whole per-pair computation is inlined into them; GCC's
// heuristics refuse for ciede2000_f (too large) without being told.
#define SKINSPACE_INLINE inline __attribute__((always_inline))

constexpr float kPi = 3.14159265358979f;
constexpr float kFltMax = 3.40282347e38f;

// CIELAB f(t), as cielab.cpp: the exact CIE fractions.
constexpr double kDelta = 6.0 / 29.0;
constexpr float kEps = float(kDelta * kDelta * kDelta);      // (6/29)^3, the break
constexpr float kLinSlope = float(1.0 / (3.0 * kDelta * kDelta));
constexpr float kLinOffset = float(4.0 / 29.0);

constexpr float kPow257 = 6103515625.0f;  // 25^7, the chroma constant of the G and R_C terms
// Pairs with |h2' - h1'| <= 180 + this (degrees) take the no-wrap branch. Above the float
// rounding of h1' - h2' (atan2_f error 1.5e-7 rad ~ 1e-5 degrees plus half an ulp of 360,
// 1.5e-5 degrees, for each hue: < 1e-4 degrees), so exact antipodes stay on the no-wrap side
// as in the double code (whose margin is 1e-9 degrees).
constexpr float kHueTieDeg = 5e-4f;
// C^7 / (C^7 + 25^7) is 1 to float precision from C = 1e4 on ((25 / 1e4)^7 = 6e-19); clamping
// there keeps C^7 finite for any finite C.
constexpr float kChromaClamp = 1e4f;

SKINSPACE_INLINE float lab_f(float t) {
    const bool cube = t > kEps;
    // The cube root sees only t > (6/29)^3, where cbrt_f is valid; the linear lanes discard it.
    const float cube_root = fast::cbrt_f(select_f(cube, t, kEps));
    return select_f(cube, cube_root, t * kLinSlope + kLinOffset);
}

// sqrt(C^7 / (C^7 + 25^7)), the chroma weight of G and R_C.
SKINSPACE_INLINE float chroma_weight(float c) {
    const float cc = select_f(c > kChromaClamp, kChromaClamp, c);
    const float c2 = cc * cc;
    const float c7 = c2 * c2 * c2 * cc;
    return std::sqrt(c7 / (c7 + kPow257));
}

// Hue angle in degrees, [0, 360]; 0 for a' = b = 0 (atan2_f(0, 0) = 0).
SKINSPACE_INLINE float hue_deg(float b, float a_prime) {
    const float h = fast::atan2_f(b, a_prime) * (180.0f / kPi);
    return h + select_f(h < 0.0f, 360.0f, 0.0f);
}

// The formula of ciede2000.cpp, step for step, with its if / else as selects. Finite input.
SKINSPACE_INLINE float ciede2000_f(float l1, float a1, float b1, float l2, float a2, float b2) {
    const float c_bar = 0.5f * (std::sqrt(a1 * a1 + b1 * b1) + std::sqrt(a2 * a2 + b2 * b2));
    const float g = 0.5f * (1.0f - chroma_weight(c_bar));
    const float a1p = (1.0f + g) * a1, a2p = (1.0f + g) * a2;
    const float c1p = std::sqrt(a1p * a1p + b1 * b1), c2p = std::sqrt(a2p * a2p + b2 * b2);
    const float h1p = hue_deg(b1, a1p), h2p = hue_deg(b2, a2p);

    const float dl = l2 - l1;
    const float dc = c2p - c1p;
    const float c12 = c1p * c2p;
    const bool chromatic = c12 > 0.0f;
    const float dh_raw = h2p - h1p;
    const bool wrap = std::abs(dh_raw) > 180.0f + kHueTieDeg;
    // wrap: dh_raw > 180 -> dh_raw - 360, dh_raw < -180 -> dh_raw + 360.
    const float dh = select_f(chromatic, dh_raw - select_f(wrap, std::copysign(360.0f, dh_raw), 0.0f), 0.0f);
    const float d_big_h = 2.0f * std::sqrt(c12) * fast::sin_f(dh * (kPi / 360.0f));

    const float l_bar = 0.5f * (l1 + l2);
    const float cp_bar = 0.5f * (c1p + c2p);
    const float h_sum = h1p + h2p;
    const float h_wrap_shift = select_f(wrap, select_f(h_sum < 360.0f, 360.0f, -360.0f), 0.0f);
    const float h_bar = select_f(chromatic, 0.5f * (h_sum + h_wrap_shift), h_sum);

    // T from cos / sin of h_bar and the multiple-angle formulas: one polynomial sin and cos of
    // (h_bar - 180) / 2 in [-pi/2, pi/2] instead of four cosines. h_bar may reach 720 only on the
    // achromatic side (h_sum there), where T is periodic and 0.015 C' T negligible; fold it.
    const float h_t = h_bar - select_f(h_bar > 360.0f, 360.0f, 0.0f);
    const float half = (h_t - 180.0f) * (kPi / 360.0f);
    const float s_half = fast::sin_f(half), c_half = fast::cos_f(half);
    const float s1 = -2.0f * s_half * c_half;            // sin h_bar
    const float c1 = 2.0f * s_half * s_half - 1.0f;      // cos h_bar
    const float c2 = 2.0f * c1 * c1 - 1.0f, s2 = 2.0f * s1 * c1;
    const float c3 = c1 * c2 - s1 * s2, s3 = s1 * c2 + c1 * s2;
    const float c4 = 2.0f * c2 * c2 - 1.0f, s4 = 2.0f * s2 * c2;
    // cos(h - 30), cos(3h + 6), cos(4h - 63) by the angle-sum formula.
    constexpr float kCos30 = 0.866025404f, kSin30 = 0.5f;
    constexpr float kCos6 = 0.994521895f, kSin6 = 0.104528463f;
    constexpr float kCos63 = 0.453990500f, kSin63 = 0.891006524f;
    const float t = 1.0f - 0.17f * (c1 * kCos30 + s1 * kSin30) + 0.24f * c2 +
                    0.32f * (c3 * kCos6 - s3 * kSin6) - 0.20f * (c4 * kCos63 + s4 * kSin63);

    const float q = (h_bar - 275.0f) * (1.0f / 25.0f);
    const float d_theta_deg = 30.0f * fast::exp_f(-q * q);
    const float r_c = 2.0f * chroma_weight(cp_bar);
    const float l50 = (l_bar - 50.0f) * (l_bar - 50.0f);
    const float s_l = 1.0f + 0.015f * l50 / std::sqrt(20.0f + l50);
    const float s_c = 1.0f + 0.045f * cp_bar;
    const float s_h = 1.0f + 0.015f * cp_bar * t;
    const float r_t = -fast::sin_f(d_theta_deg * (kPi / 90.0f)) * r_c;  // sin(2 d_theta)

    const float tl = dl / s_l;
    const float tc = dc / s_c;
    const float th = d_big_h / s_h;
    // The quadratic form is positive definite (|R_T| <= 2 sin 60 < 2); the select only absorbs
    // rounding below zero (sqrt of a negative would be NaN).
    const float sum = tl * tl + tc * tc + th * th + r_t * tc * th;
    return std::sqrt(select_f(sum > 0.0f, sum, 0.0f));
}

SKINSPACE_INLINE bool finite(float v) { return std::abs(v) <= kFltMax; }  // false for NaN and +-Inf

constexpr float kNan = __builtin_nanf("");

void check_white(const float w[3]) {
    for (int i = 0; i < 3; ++i)
        if (!(w[i] > 0.0f) || !finite(w[i]))
            throw std::invalid_argument("ciede2000_xyz_batch: white XYZ component " +
                                        std::to_string(i) + " = " + std::to_string(w[i]) +
                                        " must be positive and finite (use ColorMatcher::white_xyz())");
}

SKINSPACE_SIMD_CLONES
void xyz_loop(const float* x1, const float* y1, const float* z1, const float* x2,
              const float* y2, const float* z2, std::size_t n, const float* inv_white,
              float* out) {
    const float iwx = inv_white[0], iwy = inv_white[1], iwz = inv_white[2];
#pragma omp simd
    for (std::size_t i = 0; i < n; ++i) {
        float tx1 = x1[i] * iwx, ty1 = y1[i] * iwy, tz1 = z1[i] * iwz;
        float tx2 = x2[i] * iwx, ty2 = y2[i] * iwy, tz2 = z2[i] * iwz;
        const bool ok = finite(tx1) & finite(ty1) & finite(tz1) & finite(tx2) & finite(ty2) &
                        finite(tz2);
        // Non-finite lanes compute on zeros (no NaN through the integer bit tricks) and are
        // overwritten with NaN below.
        tx1 = select_f(ok, tx1, 0.0f), ty1 = select_f(ok, ty1, 0.0f), tz1 = select_f(ok, tz1, 0.0f);
        tx2 = select_f(ok, tx2, 0.0f), ty2 = select_f(ok, ty2, 0.0f), tz2 = select_f(ok, tz2, 0.0f);
        const float fx1 = lab_f(tx1), fy1 = lab_f(ty1), fz1 = lab_f(tz1);
        const float fx2 = lab_f(tx2), fy2 = lab_f(ty2), fz2 = lab_f(tz2);
        const float de = ciede2000_f(116.0f * fy1 - 16.0f, 500.0f * (fx1 - fy1), 200.0f * (fy1 - fz1),
                                     116.0f * fy2 - 16.0f, 500.0f * (fx2 - fy2), 200.0f * (fy2 - fz2));
        out[i] = select_f(ok, de, kNan);
    }
}

SKINSPACE_SIMD_CLONES
void lab_loop(const float* l1, const float* a1, const float* b1, const float* l2,
              const float* a2, const float* b2, std::size_t n, float* out) {
#pragma omp simd
    for (std::size_t i = 0; i < n; ++i) {
        const bool ok = finite(l1[i]) & finite(a1[i]) & finite(b1[i]) & finite(l2[i]) &
                        finite(a2[i]) & finite(b2[i]);
        const float de = ciede2000_f(select_f(ok, l1[i], 0.0f), select_f(ok, a1[i], 0.0f),
                                     select_f(ok, b1[i], 0.0f), select_f(ok, l2[i], 0.0f),
                                     select_f(ok, a2[i], 0.0f), select_f(ok, b2[i], 0.0f));
        out[i] = select_f(ok, de, kNan);
    }
}

}  // namespace

void ciede2000_xyz_batch(const float* x1, const float* y1, const float* z1, const float* x2,
                         const float* y2, const float* z2, std::size_t n,
                         const float white_xyz[3], float* out) {
    check_white(white_xyz);
    const float inv_white[3] = {1.0f / white_xyz[0], 1.0f / white_xyz[1], 1.0f / white_xyz[2]};
    xyz_loop(x1, y1, z1, x2, y2, z2, n, inv_white, out);
}

void ciede2000_lab_batch(const float* l1, const float* a1, const float* b1, const float* l2,
                         const float* a2, const float* b2, std::size_t n, float* out) {
    lab_loop(l1, a1, b1, l2, a2, b2, n, out);
}

}  // namespace skinspace
