// Determinism contract (src/mc/batching.h): results are bitwise identical for any number of
// OpenMP threads, and reproducible from (seed, stream).
#include <gtest/gtest.h>
#include <omp.h>

#include <cstring>

#include "mc/analog.h"
#include "mc/white.h"

namespace skinspace::mc {
namespace {

Medium fresnel_skin() {
    Medium m;
    m.mu_s_per_cm = 150;
    m.g = 0.8;
    m.boundary = Boundary::Fresnel;
    return m;
}

// More than two batches, last one partial, so the dynamic schedule really interleaves.
constexpr uint64_t kWalks = 5 * kWalksPerBatch + 123;

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST(Determinism, AnalogIdenticalForOneAndTwoThreads) {
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const Estimate one = simulate_analog(fresnel_skin(), 80e-4, 10.0, 1.0, kWalks, 42, 3);
    omp_set_num_threads(2);
    const Estimate two = simulate_analog(fresnel_skin(), 80e-4, 10.0, 1.0, kWalks, 42, 3);
    omp_set_num_threads(saved);
    EXPECT_TRUE(same_bits(one.R, two.R)) << one.R << " vs " << two.R;
    EXPECT_TRUE(same_bits(one.R_stderr, two.R_stderr));
    EXPECT_EQ(one.scatter_events, two.scatter_events);
    const Estimate other = simulate_analog(fresnel_skin(), 80e-4, 10.0, 1.0, kWalks, 42, 4);
    EXPECT_NE(one.R, other.R) << "a different stream must give different walks";
}

TEST(Determinism, WhiteIdenticalForOneAndTwoThreads) {
    const std::vector<double> t = {20e-4, 80e-4, 300e-4};
    const int saved = omp_get_max_threads();
    omp_set_num_threads(1);
    const WhiteWalks one = trace_white(fresnel_skin(), t, 0.5, kWalks, 42, 3);
    omp_set_num_threads(2);
    const WhiteWalks two = trace_white(fresnel_skin(), t, 0.5, kWalks, 42, 3);
    omp_set_num_threads(saved);
    EXPECT_EQ(one.weight, two.weight);
    EXPECT_EQ(one.path_total_cm, two.path_total_cm);
    EXPECT_EQ(one.path_epi_cm, two.path_epi_cm);
    EXPECT_EQ(one.scatter_events, two.scatter_events);
    EXPECT_TRUE(same_bits(reweight_white(one, 1, 10.0, 1.0).R, reweight_white(two, 1, 10.0, 1.0).R));
}

}  // namespace
}  // namespace skinspace::mc
