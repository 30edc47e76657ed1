// Spectrum -> XYZ throughput of ColorMatcher's batch path (what the bake and the reports use),
// and the per-pixel fit residual CIEDE2000(Lab(XYZ1), Lab(XYZ2)): the scalar double path against
// the float batch path (ciede2000_batch.h), one thread, on the same skin-like pairs.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "color/ciede2000.h"
#include "color/ciede2000_batch.h"
#include "color/cielab.h"
#include "color/color_matcher.h"
#include "core/wavelength_grid.h"

static void BM_xyz_batch(benchmark::State& state) {
    const std::vector<double> g = skinspace::uniform_grid_nm(380, 1000, 2);
    const skinspace::ColorMatcher m(g, "D65", "2");
    const Eigen::MatrixXf spectra = Eigen::MatrixXf::Random(state.range(0), Eigen::Index(g.size())).cwiseAbs();
    for (auto _ : state) benchmark::DoNotOptimize(m.xyz(spectra));
    state.counters["spectra_per_s"] = benchmark::Counter(double(state.range(0)) * double(state.iterations()),
                                                         benchmark::Counter::kIsRate);
}
BENCHMARK(BM_xyz_batch)->Arg(20000)->Unit(benchmark::kMillisecond)->UseRealTime();

namespace {

// n pairs: skin-like CIELAB colours and a second colour ~2 dE76 away per axis (a fit residual),
// as float XYZ (D65 white), structure-of-arrays. Fixed seed.
struct ResidualPairs {
    std::vector<float> c[6];
    float white[3] = {0.9504296694021496f, 1.0f, 1.0888005470297513f};
    explicit ResidualPairs(std::size_t n) {
        const Eigen::Vector3d w(white[0], white[1], white[2]);
        std::mt19937_64 rng(7);
        std::uniform_real_distribution<double> l(20, 85), a(0, 35), b(0, 40);
        std::normal_distribution<double> d(0.0, 2.0);
        for (auto& v : c) v.resize(n);
        for (std::size_t i = 0; i < n; ++i) {
            const Eigen::Vector3d lab(l(rng), a(rng), b(rng));
            const Eigen::Vector3d p = skinspace::lab_to_xyz(lab, w);
            const Eigen::Vector3d q = skinspace::lab_to_xyz(lab + Eigen::Vector3d(d(rng), d(rng), d(rng)), w);
            for (int k = 0; k < 3; ++k) c[k][i] = float(p[k]), c[3 + k][i] = float(q[k]);
        }
    }
};

}  // namespace

static void BM_ciede2000_xyz_scalar_double(benchmark::State& state) {
    const std::size_t n = std::size_t(state.range(0));
    const ResidualPairs p(n);
    const Eigen::Vector3d w(p.white[0], p.white[1], p.white[2]);
    std::vector<double> out(n);
    for (auto _ : state) {
        for (std::size_t i = 0; i < n; ++i)
            out[i] = skinspace::ciede2000(
                skinspace::xyz_to_lab(Eigen::Vector3d(p.c[0][i], p.c[1][i], p.c[2][i]), w),
                skinspace::xyz_to_lab(Eigen::Vector3d(p.c[3][i], p.c[4][i], p.c[5][i]), w));
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
}
BENCHMARK(BM_ciede2000_xyz_scalar_double)->Arg(1 << 16)->Unit(benchmark::kMicrosecond);

static void BM_ciede2000_xyz_batch_float(benchmark::State& state) {
    const std::size_t n = std::size_t(state.range(0));
    const ResidualPairs p(n);
    std::vector<float> out(n);
    for (auto _ : state) {
        skinspace::ciede2000_xyz_batch(p.c[0].data(), p.c[1].data(), p.c[2].data(), p.c[3].data(),
                                       p.c[4].data(), p.c[5].data(), n, p.white, out.data());
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
}
BENCHMARK(BM_ciede2000_xyz_batch_float)->Arg(1 << 16)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
