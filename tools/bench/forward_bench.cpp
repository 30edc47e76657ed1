// forward_bench: ForwardMap throughput, colours/s (XYZ + linear sRGB + CIELAB) and full
// spectra/s, on 1 and 2 threads (issue 4: >= 20 M colours/s, >= 0.5 M spectra/s on 2 cores).
// BM_Colors / BM_Spectra time the batch methods (the fast path); the *Reference benchmarks
// run the same batches through the double single-item path, color() / spectrum(), in an
// OpenMP loop (what the batches were before issue 4), for a same-run comparison.
// Table: $SKINSPACE_BENCH_TABLE, else lut/default.h5.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdlib>
#include <random>

#include "core/paths.h"
#include "forward/forward_map.h"
#include "table/table_io.h"

using namespace skinspace;

namespace {

const ForwardMap& forward() {
    static ForwardMap f = [] {
        const char* env = std::getenv("SKINSPACE_BENCH_TABLE");
        std::string path = env ? env : default_table_path();
        return ForwardMap(std::make_shared<const SkinTable>(read_table(path, TableReadOptions{false})));
    }();
    return f;
}

std::vector<SkinParams> tones(size_t n) {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> U(0, 1);
    std::vector<SkinParams> v(n);
    for (auto& p : v) {
        p.melanin = 0.005 + 0.4 * U(rng);
        p.eumelanin_ratio = 0.7 + 0.08 * U(rng);
        p.blood = 0.001 + 0.2 * U(rng);
        p.oxygenation = 0.6 + 0.3 * U(rng);
        p.thickness_um = 50 + 200 * U(rng);
    }
    return v;
}

void BM_Colors(benchmark::State& state) {
    const ForwardMap& f = forward();
    omp_set_num_threads(int(state.range(0)));
    auto p = tones(1 << 16);
    std::vector<ForwardColor> out(p.size());
    for (auto _ : state) {
        f.colors(p.data(), p.size(), out.data());
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(p.size()));
}
BENCHMARK(BM_Colors)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_Spectra(benchmark::State& state) {
    const ForwardMap& f = forward();
    omp_set_num_threads(int(state.range(0)));
    auto p = tones(1 << 12);
    std::vector<float> out(p.size() * f.table().wavelengths());
    for (auto _ : state) {
        f.spectra(p.data(), p.size(), out.data());
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(p.size()));
}
BENCHMARK(BM_Spectra)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_ColorsReference(benchmark::State& state) {
    const ForwardMap& f = forward();
    omp_set_num_threads(int(state.range(0)));
    auto p = tones(1 << 16);
    std::vector<ForwardColor> out(p.size());
    for (auto _ : state) {
#pragma omp parallel for schedule(static)
        for (long i = 0; i < long(p.size()); ++i) out[size_t(i)] = f.color(p[size_t(i)]);
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(p.size()));
}
BENCHMARK(BM_ColorsReference)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_SpectraReference(benchmark::State& state) {
    const ForwardMap& f = forward();
    omp_set_num_threads(int(state.range(0)));
    auto p = tones(1 << 12);
    const size_t W = f.table().wavelengths();
    std::vector<float> out(p.size() * W);
    for (auto _ : state) {
#pragma omp parallel
        {
            std::vector<double> s(W);
#pragma omp for schedule(static)
            for (long i = 0; i < long(p.size()); ++i) {
                f.spectrum(p[size_t(i)], s.data());
                for (size_t l = 0; l < W; ++l) out[size_t(i) * W + l] = float(s[l]);
            }
        }
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(p.size()));
}
BENCHMARK(BM_SpectraReference)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
