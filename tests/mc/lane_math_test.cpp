// The branch-free math of the white walk kernel (src/mc/lane_math.h) against the standard
// library and the scalar generator.
#include "mc/lane_math.h"

#include <gtest/gtest.h>

#include <cmath>

#include "mc/rng.h"

namespace skinspace::mc {
namespace {

// Error of log_positive in units in the last place of std::log's result.
double ulp_error(double x) {
    const double ref = std::log(x), got = lane::log_positive(x);
    if (ref == 0.0) return got == 0.0 ? 0.0 : INFINITY;
    return std::abs(got - ref) / (std::nextafter(std::abs(ref), INFINITY) - std::abs(ref));
}

// The flight lengths come from -log(u), u in (0, 1] with 52-bit resolution: the whole range,
// the neighbourhood of 1 (ln x ~ x - 1, where cancellation would show) and the fold at sqrt 2.
TEST(LaneMath, LogWithinTwoUlpOfStdLog) {
    // 2 ulp: the series and the split ln 2 each round a few times; std::log is <= 1 ulp.
    constexpr double kMaxUlp = 2.0;
    Rng rng(1, 2, 3);
    double worst = 0;
    for (int i = 0; i < 200000; ++i) {
        const double u = lane::uniform_from_bits(rng.next_u64());
        worst = std::max(worst, ulp_error(1.0 - u));
    }
    for (double x = 0.999; x < 1.001; x += 1.3e-7) worst = std::max(worst, ulp_error(x));
    for (double x : {0x1.0p-52, 0.5, 0.70710678118654746, 0.70710678118654757, 1.0,
                     1.4142135623730949, 1.4142135623730951, 2.0, 1e300, 3e-308})
        worst = std::max(worst, ulp_error(x));
    EXPECT_LE(worst, kMaxUlp);
    std::printf("  worst log error: %.3g ulp\n", worst);
    EXPECT_EQ(lane::log_positive(1.0), 0.0);
}

TEST(LaneMath, UniformFromBitsIsInUnitIntervalAndUsesTopBits) {
    EXPECT_EQ(lane::uniform_from_bits(0), 0.0);
    EXPECT_EQ(lane::uniform_from_bits(~0ULL), 1.0 - 0x1.0p-52);
    EXPECT_EQ(lane::uniform_from_bits(1ULL << 63), 0.5);
    EXPECT_EQ(lane::uniform_from_bits(0xFFFULL), 0.0);  // the 12 weak low bits are dropped
}

TEST(LaneMath, XoshiroStepEqualsRng) {
    Rng a(7, 8, 9);
    uint64_t s[4];
    a.state(s);
    for (int i = 0; i < 100; ++i) ASSERT_EQ(lane::xoshiro_next(s[0], s[1], s[2], s[3]), a.next_u64());
}

}  // namespace
}  // namespace skinspace::mc
