// inverse_bench: inverse throughput on 1 and 2 threads (issue 4: cache path >= 50 M colours/s,
// FLANN + refine >= 0.3 M colours/s on 2 cores).
//   BM_CacheLookup        RgbCache::lookup_batch (trilinear, natural parameters + occlusion)
//   BM_CacheRefine        RgbCache::invert_batch (InverseResult: true residual, uncertainties;
//                         refinement never / in untrusted cells / always)
//   BM_FlannRefine        InverseMap::invert_batch (kNN + LM + uncertainty)
// Table: $SKINSPACE_BENCH_TABLE, else lut/default.h5; its cache <table>.cache when present,
// else one built in memory at $SKINSPACE_BENCH_CACHE_RESOLUTION (default 32; build time is
// not measured). Colours: forward colours of random typical tones, occlusion 1.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "core/paths.h"
#include "inverse/cache_store.h"
#include "inverse/maps_csv.h"
#include "inverse/rgb_cache.h"
#include "table/table_io.h"

using namespace skinspace;

namespace {

std::string table_path() {
    const char* env = std::getenv("SKINSPACE_BENCH_TABLE");
    return env ? env : default_table_path();
}

const InverseMap& inverse() {
    static InverseMap inv(std::make_shared<const ForwardMap>(
        std::make_shared<const SkinTable>(read_table(table_path(), TableReadOptions{false}))));
    return inv;
}

const RgbCache& cache() {
    static RgbCache c = [] {
        const std::string p = cache_path_for(table_path());
        std::string why;
        if (auto c = load_usable_cache(inverse(), p, why)) return std::move(*c);
        RgbCacheOptions o;
        const char* r = std::getenv("SKINSPACE_BENCH_CACHE_RESOLUTION");
        o.resolution = r ? std::atoi(r) : 32;
        return RgbCache::build(inverse(), o);
    }();
    return c;
}

std::vector<float> colours(size_t n) {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> U(0, 1);
    std::vector<SkinParams> p(n);
    for (auto& s : p) {
        s.melanin = 0.005 + 0.4 * U(rng);
        s.eumelanin_ratio = 0.7 + 0.08 * U(rng);
        s.blood = 0.001 + 0.2 * U(rng);
        s.oxygenation = 0.6 + 0.3 * U(rng);
        s.thickness_um = 50 + 200 * U(rng);
    }
    std::vector<ForwardColor> c(n);
    inverse().forward().colors(p.data(), n, c.data());
    std::vector<float> rgb(3 * n);
    for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) rgb[3 * i + k] = float(c[i].rgb_linear[k]);
    return rgb;
}

// Second argument 1: the colours sorted by green then red, so neighbouring colours share lattice
// cells as a texture's neighbouring pixels do (0: random order, every lookup a cache miss).
void BM_CacheLookup(benchmark::State& state) {
    const RgbCache& c = cache();
    omp_set_num_threads(int(state.range(0)));
    const size_t n = 1 << 20;
    auto rgb = colours(n);
    if (state.range(1)) {
        std::vector<std::array<float, 3>> v(n);
        for (size_t i = 0; i < n; ++i) v[i] = {rgb[3 * i + 1], rgb[3 * i], rgb[3 * i + 2]};
        std::sort(v.begin(), v.end());
        for (size_t i = 0; i < n; ++i) {
            rgb[3 * i] = v[i][1];
            rgb[3 * i + 1] = v[i][0];
            rgb[3 * i + 2] = v[i][2];
        }
    }
    std::vector<CacheSample> out(n);
    for (auto _ : state) {
        c.lookup_batch(rgb.data(), n, out.data());
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
}
BENCHMARK(BM_CacheLookup)->ArgsProduct({{1, 2}, {0, 1}})->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_CacheRefine(benchmark::State& state) {
    const RgbCache& c = cache();
    omp_set_num_threads(int(state.range(0)));
    const size_t n = 1 << 12;
    auto rgb = colours(n);
    std::vector<InverseResult> out(n);
    for (auto _ : state) {
        c.invert_batch(inverse(), rgb.data(), n, out.data(), CacheRefine(state.range(1)));
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
}
// Second argument: CacheRefine (0 never, 1 untrusted, 2 always).
BENCHMARK(BM_CacheRefine)->ArgsProduct({{1, 2}, {0, 1, 2}})->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_FlannRefine(benchmark::State& state) {
    const InverseMap& inv = inverse();
    omp_set_num_threads(int(state.range(0)));
    const size_t n = 1 << 12;
    auto rgb = colours(n);
    std::vector<InverseResult> out(n);
    for (auto _ : state) {
        inv.invert_batch(rgb.data(), n, out.data());
        benchmark::DoNotOptimize(out.data());
    }
    state.SetItemsProcessed(int64_t(state.iterations()) * int64_t(n));
}
BENCHMARK(BM_FlannRefine)->Arg(1)->Arg(2)->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
