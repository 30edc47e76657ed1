#pragma once
// Branch-free float exp / ln / cbrt / atan2 / sin / cos, a double cbrt and a lane select: the
// project's one home of fast math, for loops that GCC and Clang vectorise (`#pragma omp simd`): plain arithmetic and integer bit manipulation, no libm
// calls (glibc's are scalar and would keep the loop scalar). Used by the colour batch path
// (ciede2000_batch.cpp), the RGB cache's batch lookup, the MLP and the forward batch path. The one home of the project's fast float math. Each
// function states its valid domain; outside it the result is finite garbage, not a trap. None
// is meant for NaN / Inf: callers screen those first. Pure functions, thread-safe.
//
// The polynomial coefficients of atan / sin / cos are our own minimax fits (Lawson's iteratively
// reweighted least squares, absolute error, on 1500 Chebyshev points; C. L. Lawson, "Contributions
// to the theory of linear least maximum approximation", PhD thesis, UCLA 1961), rounded to float.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

// SKINSPACE_SIMD_CLONES: compile a hot loop twice, for x86-64-v3 (AVX2: 8 floats a vector) and
// for the baseline (SSE2), and pick one at load time by CPU (GCC / Clang ifunc, ELF only). The
// build targets plain x86-64, so without it the loops run 4 floats wide. Results differ
// between the clones only in rounding (the v3 clone may contract a * b + c into an FMA).
#if defined(__x86_64__) && defined(__ELF__) && (defined(__GNUC__) || defined(__clang__))
#define SKINSPACE_SIMD_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define SKINSPACE_SIMD_CLONES
#endif

namespace skinspace::fast {

// c ? a : b on the bits, so it vectorises as and / andnot / or. (GCC 12 keeps a ?: on floats
// as a branch under the default -ftrapping-math, which keeps the whole loop scalar.) Exact for
// every a, b, NaN included.
inline float select_f(bool c, float a, float b) {
    const int32_t m = -int32_t(c);
    int32_t ia, ib;
    std::memcpy(&ia, &a, sizeof ia);
    std::memcpy(&ib, &b, sizeof ib);
    const int32_t r = (ia & m) | (ib & ~m);
    float out;
    std::memcpy(&out, &r, sizeof out);
    return out;
}

// The bits of a float as int32 (monotonic in x for x >= +0: range checks on the bits stay
// integer compares, which vectorise where float compares under -ftrapping-math do not).
inline int32_t bits_of(float x) {
    int32_t i;
    std::memcpy(&i, &x, sizeof i);
    return i;
}

// ln x in float for a positive, normal, finite x: |error| < 1.1e-7 (1 + |ln x|) (checked
// against double log over 1e-29 .. 1e29). x = m 2^e with m in [sqrt 1/2, sqrt 2), found in
// integer arithmetic on the bits (e = floor(log2(x / sqrt 1/2))); ln m = 2 atanh(s),
// s = (m - 1) / (m + 1), |s| <= 0.172, by its series to s^9 (truncation < 1e-9). No branches or
// float compares, so a block loop over it vectorises; glibc's logf is a scalar call.
inline float ln_f(float x) {
    const int32_t i = bits_of(x);
    const int32_t e = (i - 0x3f3504f3) >> 23;  // 0x3f3504f3 = bits of sqrt(1/2)
    const int32_t mi = i - e * (1 << 23);
    float m;
    std::memcpy(&m, &mi, sizeof m);
    const float s = (m - 1.0f) / (m + 1.0f), s2 = s * s;
    const float series = 1.0f + s2 * (1.0f / 3 + s2 * (1.0f / 5 + s2 * (1.0f / 7 + s2 * (1.0f / 9))));
    return float(e) * 0.693147181f + 2.0f * s * series;
}

// e^x in float for finite x. Relative error < 2e-7 for x in [-87, 88]; x is clamped into that
// range first (results saturate at ~1.6e-38 and ~1.7e38), so no Inf / denormal is produced.
// (The clamp is arithmetic on the comparison results: with a ?: GCC 12 keeps the loop scalar
// under the default -ftrapping-math.) Range reduction x = k ln2 + r with ln2 split in two (Cody-Waite), then the Cephes
// expf polynomial on |r| <= ln2 / 2 (S. L. Moshier, Cephes Math Library, expf.c).
inline float exp_f(float x) {
    x += float(x < -87.0f) * (-87.0f - x);
    x -= float(x > 88.0f) * (x - 88.0f);
    // floor(x log2 e + 1/2) through a truncating conversion of a positive number (the +128
    // keeps it positive for every clamped x), which vectorises without SSE4.1 roundps.
    const int32_t k_biased = int32_t(x * 1.44269504088896341f + 128.5f);
    const float k = float(k_biased - 128);
    float r = x - k * 0.693359375f;
    r = r - k * -2.12194440e-4f;
    float p = 1.9875691500e-4f;
    p = p * r + 1.3981999507e-3f;
    p = p * r + 8.3334519073e-3f;
    p = p * r + 4.1665795894e-2f;
    p = p * r + 1.6666665459e-1f;
    p = p * r + 5.0000001201e-1f;
    const float y = p * (r * r) + r + 1.0f;
    const int32_t bits = (k_biased - 128 + 127) << 23;  // 2^k, k in [-126, 127]: a normal float
    float scale;
    std::memcpy(&scale, &bits, sizeof scale);
    return y * scale;
}

// Cube root of a positive normal float (2^-126 <= x <= FLT_MAX), relative error < 1e-7 (~1 ulp;
// measured 9.7e-8 on [0.008, 2]). Seed for x^(-1/3) from the exponent bits (the "magic
// constant" trick: 4/3 2^23 (127 - 0.0450466), the bits divided by 3 in float arithmetic), two
// Newton steps r <- r (4 - x r^3) / 3 (quadratic: 3.5e-2 -> 2.5e-3 -> 1.2e-5), y = x r^2, and a
// last Newton step on y^3 = x itself (1.2e-5 -> ~1e-10, below float rounding). The products
// are ordered so that no intermediate leaves the normal range. No division.
inline float cbrt_f(float x) {
    int32_t i;
    std::memcpy(&i, &x, sizeof i);
    i = 0x54a2fa8c - int32_t(float(i) * (1.0f / 3.0f));
    float r;
    std::memcpy(&r, &i, sizeof r);
    for (int it = 0; it < 2; ++it) r = r * (4.0f - (x * r) * (r * r)) * (1.0f / 3.0f);
    const float y = (x * r) * r;
    // y carries the rounding of the steps above (~4e-7). One Newton step on y^3 = x with
    // 1 / (3 y^2) ~ r^2 / 3 leaves only the rounding of y^3 - x, divided by 3.
    return y - (y * y * y - x) * (r * r) * (1.0f / 3.0f);
}

// atan2(y, x) in radians, in [-pi, pi], for finite y, x; atan2(+-0, +-0) = +-0 (the CIEDE2000
// hue convention wants 0 there), other signed zeros as std::atan2. Absolute error < 1.5e-7 (fit 3.8e-8 on
// [0, 1] plus float rounding of the octant reflections). Octant reduction to r = min / max of
// |x|, |y| in [0, 1], then atan r = r P(r^2) with P of degree 7.
inline float atan2_f(float y, float x) {
    constexpr float kPi = 3.14159265358979f;
    const float ax = std::abs(x), ay = std::abs(y);
    const bool steep = ay > ax;
    const float mx = select_f(steep, ay, ax), mn = select_f(steep, ax, ay);
    // + FLT_MIN: 0 / 0 -> 0 for the origin; changes r only for mx below ~1e-31.
    const float r = mn / (mx + 1.17549435e-38f);
    const float r2 = r * r;
    float p = -0.00405423576f;
    p = p * r2 + 0.021861719f;
    p = p * r2 - 0.0559104756f;
    p = p * r2 + 0.0964205638f;
    p = p * r2 - 0.139085725f;
    p = p * r2 + 0.199465543f;
    p = p * r2 - 0.333298594f;
    p = p * r2 + 0.999999344f;
    float t = r * p;
    t = select_f(steep, 0.5f * kPi - t, t);
    t = select_f(x < 0.0f, kPi - t, t);
    return std::copysign(t, y);  // t >= 0 here
}

// sin x for |x| <= pi / 2 (a little beyond is fine): x (1 + x^2 P(x^2)), P of degree 3;
// absolute error of the fit 4.6e-9, so float rounding dominates. Exact sin x ~ x for small x.
inline float sin_f(float x) {
    const float x2 = x * x;
    float p = 2.60005481e-06f;
    p = p * x2 - 0.000198066147f;
    p = p * x2 + 0.00833301712f;
    p = p * x2 - 0.166666567f;
    return x + x * x2 * p;
}

// cos x for |x| <= pi / 2: 1 + x^2 P(x^2), P of degree 4; fit error 2.4e-10.
inline float cos_f(float x) {
    const float x2 = x * x;
    float p = -2.60771088e-07f;
    p = p * x2 + 2.47618864e-05f;
    p = p * x2 - 0.00138884038f;
    p = p * x2 + 0.0416666418f;
    p = p * x2 - 0.5f;
    return 1.0f + x2 * p;
}

// Double cube roots for the forward batch paths (forward_batch.cpp).
// Cube root of a positive, finite, normal double, to ~2 ulp. Initial guess of x^(-1/3) from the
// exponent bits (the "magic constant" trick, constant for double: 4/3 2^52 (1023 - 0.0450466)),
// four Newton steps r <- r (4 - x r^3) / 3 (quadratic: 3.5e-2 -> 2.5e-3 -> 1e-5 -> 3e-10 ->
// < 1e-16), then cbrt(x) = x r^2. No division. Callers route 0, negatives, denormals and
// non-finite values to std::cbrt.
inline double cbrt_pos(double x) {
    uint64_t i;
    std::memcpy(&i, &x, sizeof i);
    i = 0x553f09fc49d9b000ULL - i / 3;
    double r;
    std::memcpy(&r, &i, sizeof r);
    for (int it = 0; it < 4; ++it) r = r * (4.0 - x * (r * r * r)) * (1.0 / 3.0);
    return x * (r * r);
}

// Cube root for 1e-30 <= x <= 1e30, to ~1e-9 relative; vectorises (SSE2 is enough). The same
// Newton iteration as cbrt_pos, seeded through float (magic constant 4/3 2^23 (127 - 0.0450466),
// the exponent bits divided by 3 in float arithmetic: exact to ~1e-5, far inside the seed's
// 3.5 %), three steps (3.5e-2 -> 2.5e-3 -> 1.2e-5 -> 3e-10).
inline double cbrt_fast(double x) {
    const float xf = float(x);
    int32_t i;
    std::memcpy(&i, &xf, sizeof i);
    i = 0x54a2fa8c - int32_t(float(i) * (1.0f / 3.0f));
    float rf;
    std::memcpy(&rf, &i, sizeof rf);
    double r = rf;
    for (int it = 0; it < 3; ++it) r = r * (4.0 - x * (r * r * r)) * (1.0 / 3.0);
    return x * (r * r);
}

inline double cbrt_d(double x) {
    return (x >= 1e-300 && x <= 1e300) ? cbrt_pos(x) : std::cbrt(x);
}

}  // namespace skinspace::fast
