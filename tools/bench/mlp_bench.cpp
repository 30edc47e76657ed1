// mlp_bench: MLP encoder throughput (issue 5: >= 2 M colours/s on 2 cores) on 1 and 2 threads.
//   BM_MlpEncode   SkinMlp::encode (ln rgb features, batched float products, sigmoid box)
//   BM_MlpInvert   SkinMlp::estimate (encode + warp back to natural units + occlusion)
//   BM_MlpDecode   SkinMlp::decode, colour only and with the 311-wavelength spectrum
// Weights: $SKINSPACE_BENCH_MLP, else lut/default_mlp.bin (no table is loaded). Colours: a
// skin-like spread in linear sRGB, fixed seed, 1 M per iteration.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cstdlib>
#include <random>

#include "core/paths.h"
#include "mlp/skin_mlp.h"

using namespace skinspace;

namespace {

const SkinMlp& mlp() {
    static const SkinMlp m = [] {
        const char* env = std::getenv("SKINSPACE_BENCH_MLP");
        return SkinMlp::load(env ? env : mlp_path_for(default_table_path()));
    }();
    return m;
}

std::vector<float> colours(size_t n) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<float> U(0, 1);
    std::vector<float> v(3 * n);
    for (size_t i = 0; i < n; ++i) {
        const float y = 0.02f + 0.5f * U(rng);
        v[3 * i] = y * (1.2f + 0.3f * U(rng));
        v[3 * i + 1] = y * (0.8f + 0.1f * U(rng));
        v[3 * i + 2] = y * (0.6f + 0.15f * U(rng));
    }
    return v;
}

constexpr size_t kN = 1 << 20;

void BM_MlpEncode(benchmark::State& st) {
    omp_set_num_threads(int(st.range(0)));
    const auto rgb = colours(kN);
    std::vector<float> fit(6 * kN);
    for (auto _ : st) {
        mlp().encode(rgb.data(), kN, fit.data());
        benchmark::DoNotOptimize(fit.data());
    }
    st.SetItemsProcessed(int64_t(st.iterations()) * int64_t(kN));
}
BENCHMARK(BM_MlpEncode)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MlpInvert(benchmark::State& st) {
    omp_set_num_threads(int(st.range(0)));
    const auto rgb = colours(kN);
    std::vector<SkinParams> params(kN);
    std::vector<double> occlusion(kN);
    for (auto _ : st) {
        mlp().estimate(rgb.data(), kN, params.data(), occlusion.data());
        benchmark::DoNotOptimize(params.data());
    }
    st.SetItemsProcessed(int64_t(st.iterations()) * int64_t(kN));
}
BENCHMARK(BM_MlpInvert)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MlpDecode(benchmark::State& st) {
    omp_set_num_threads(2);
    const size_t n = st.range(0) ? (1 << 14) : kN;
    std::vector<float> u(5 * n), lnrgb(3 * n), spectra(st.range(0) ? n * mlp().wavelengths_nm.size() : 0);
    std::mt19937_64 rng(6);
    for (size_t i = 0; i < n; ++i)
        for (int d = 0; d < 5; ++d) {
            const double lo = mlp().scaling.box_lo[size_t(d)], hi = mlp().scaling.box_hi[size_t(d)];
            u[5 * i + size_t(d)] = float(lo + (hi - lo) * std::uniform_real_distribution<double>(0, 1)(rng));
        }
    for (auto _ : st) {
        mlp().decode(u.data(), n, lnrgb.data(), st.range(0) ? spectra.data() : nullptr);
        benchmark::DoNotOptimize(lnrgb.data());
    }
    st.SetItemsProcessed(int64_t(st.iterations()) * int64_t(n));
}
BENCHMARK(BM_MlpDecode)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
