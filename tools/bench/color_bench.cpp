// Spectrum -> XYZ throughput of ColorMatcher's batch path (what the bake and the reports use).
#include <benchmark/benchmark.h>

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
BENCHMARK_MAIN();
