#pragma once
// Branch-free double cbrt for the forward batch paths (forward_batch.cpp), written as plain
// arithmetic and integer bit manipulation so GCC / Clang vectorise the loops that call them
// (`#pragma omp simd`); glibc's exp / cbrt are scalar calls and cost more than the whole 5-D
// interpolation. The float exp_f and SKINSPACE_SIMD_CLONES these loops also use live in
// color/fast_math_f.h, shared with the colour batch path. Pure functions, thread-safe.
// Internal to src/forward.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "color/fast_math_f.h"  // SKINSPACE_SIMD_CLONES, exp_f

namespace skinspace::fast {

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
