// The white walk kernel's ISA variants (src/mc/white_lanes.h) give bitwise the same walks, so
// a table does not depend on the vector width of the machine that baked it. Variants this CPU
// cannot run are skipped (reported), the baseline is always compared against.
#include "mc/white_lanes.h"

#include <gtest/gtest.h>

#include <vector>

namespace skinspace::mc::detail {
namespace {

WhiteBatchOut run_batch(KernelIsa isa, const Medium& m, const std::vector<double>& t, double mu_a_min) {
    WhiteRun run;
    run.medium = &m;
    run.thickness_cm = t.data();
    run.thickness_count = t.size();
    run.mu_a_min_per_cm = mu_a_min;
    run.max_events_per_walk = 10'000'000;
    WhiteBatchOut out;
    trace_white_batch_with(isa, run, 11, 22, 3, kWalksPerBatch, out);
    return out;
}

void expect_same(const WhiteBatchOut& a, const WhiteBatchOut& b) {
    EXPECT_EQ(a.weight, b.weight);
    EXPECT_EQ(a.path_total, b.path_total);
    EXPECT_EQ(a.path_epi, b.path_epi);
    EXPECT_EQ(a.t_weight, b.t_weight);
    EXPECT_EQ(a.t_path_total, b.t_path_total);
    EXPECT_EQ(a.t_path_epi, b.t_path_epi);
    EXPECT_EQ(a.events, b.events);
    EXPECT_EQ(a.capped, b.capped);
}

// Both exits, Fresnel reflections, roulette and several thicknesses: every branch of the kernel.
TEST(WhiteDispatch, EveryIsaGivesTheSameBits) {
    Medium fresnel_slab;
    fresnel_slab.mu_s_per_cm = 150;
    fresnel_slab.g = 0.8;
    fresnel_slab.boundary = Boundary::Fresnel;
    fresnel_slab.slab_thickness_cm = 0.05;
    Medium iso_semi;
    iso_semi.mu_s_per_cm = 100;
    iso_semi.g = 0.0;
    const std::vector<double> t = {0.0, 20e-4, 80e-4, 300e-4};
    for (const Medium* m : {&fresnel_slab, &iso_semi}) {
        const WhiteBatchOut base = run_batch(KernelIsa::Baseline, *m, t, 0.5);
        ASSERT_GT(base.weight.size(), 0u);
        for (KernelIsa isa : {KernelIsa::Avx2, KernelIsa::Avx512}) {
            if (!kernel_isa_supported(isa)) {
                std::printf("  ISA variant %d not supported here: skipped\n", int(isa));
                continue;
            }
            SCOPED_TRACE(int(isa));
            expect_same(base, run_batch(isa, *m, t, 0.5));
        }
    }
}

}  // namespace
}  // namespace skinspace::mc::detail
