#pragma once
// Branch-free scalar math for the lane loops of the white walk kernel (white_lanes.cpp): written
// with basic IEEE operations only (+ - * /, sqrt, integer bit operations), so that the compiler
// can vectorise loops that call them (std::log has no vector form without -ffast-math), and so
// that every SIMD width gives bitwise the same result (with -ffp-contract=off: no FMA
// contraction). Pure, inline, thread-safe; no argument checks (hot path).
#include <cstdint>
#include <cstring>

namespace skinspace::mc::lane {

inline double bits_to_double(uint64_t b) {
    double d;
    std::memcpy(&d, &b, sizeof d);
    return d;
}

inline uint64_t double_to_bits(double d) {
    uint64_t b;
    std::memcpy(&b, &d, sizeof b);
    return b;
}

// Uniform in [0, 1) with 52 random bits from the top bits of a 64-bit random word: the word's
// bits become the mantissa of a double in [1, 2) (no integer -> double conversion, which AVX2
// lacks for 64-bit integers).
inline double uniform_from_bits(uint64_t r) {
    return bits_to_double(0x3FF0000000000000ULL | (r >> 12)) - 1.0;
}

// Natural logarithm of a positive normal finite x. x = 2^e m with m in [sqrt(1/2), sqrt(2)),
// ln m = 2 atanh(f), f = (m - 1)/(m + 1), |f| <= 0.1716, by its odd series through f^21
// (truncation < 0.1716^23 / 23 < 1e-18 relative). Measured against std::log: <= 2 ulp
// (tests/mc/lane_math_test.cpp).
inline double log_positive(double x) {
    const uint64_t b = double_to_bits(x);
    // Unbiased exponent as a double without an int64 -> double conversion: 2^52 + biased
    // exponent is exact in a double's mantissa.
    double ed = bits_to_double(0x4330000000000000ULL | (b >> 52)) - 4503599627371519.0;
    double m = bits_to_double((b & 0x000FFFFFFFFFFFFFULL) | 0x3FF0000000000000ULL);
    // m in [1, 2): fold the upper part to [sqrt(1/2), 1) so |f| stays small.
    const bool high = m > 1.4142135623730951;
    m = high ? 0.5 * m : m;
    ed = high ? ed + 1.0 : ed;
    const double f = (m - 1.0) / (m + 1.0);
    const double f2 = f * f;
    double p = 1.0 / 21.0;
    p = p * f2 + 1.0 / 19.0;
    p = p * f2 + 1.0 / 17.0;
    p = p * f2 + 1.0 / 15.0;
    p = p * f2 + 1.0 / 13.0;
    p = p * f2 + 1.0 / 11.0;
    p = p * f2 + 1.0 / 9.0;
    p = p * f2 + 1.0 / 7.0;
    p = p * f2 + 1.0 / 5.0;
    p = p * f2 + 1.0 / 3.0;
    // ln 2 split so that e * kLn2Hi is exact (kLn2Hi has 32 significant bits, |e| < 2^11).
    constexpr double kLn2Hi = 6.93147180369123816490e-01;
    constexpr double kLn2Lo = 1.90821492927058770002e-10;
    const double ln_m = 2.0 * f + 2.0 * f * f2 * p;
    return ed * kLn2Hi + (ed * kLn2Lo + ln_m);
}

// One xoshiro256+ step on a state held in four separate words (the same generator as Rng).
inline uint64_t xoshiro_next(uint64_t& s0, uint64_t& s1, uint64_t& s2, uint64_t& s3) {
    const uint64_t result = s0 + s3;
    const uint64_t t = s1 << 17;
    s2 ^= s0;
    s3 ^= s1;
    s1 ^= s2;
    s0 ^= s3;
    s2 ^= t;
    s3 = (s3 << 45) | (s3 >> 19);
    return result;
}

}  // namespace skinspace::mc::lane
