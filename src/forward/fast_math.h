#pragma once
// Branch-free exp / cbrt for the forward batch paths (forward_batch.cpp). Written as plain
// arithmetic and integer bit manipulation so GCC / Clang vectorise the loops that call them
// (`#pragma omp simd`); glibc's exp / cbrt are scalar calls and cost more than the whole
// 5-D interpolation. Pure functions, thread-safe. Internal to src/forward.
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
