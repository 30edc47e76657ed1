// Cost of the Monte Carlo stage (src/mc) at skin-like settings, MODEL.md scattering:
//   mu_s'(lambda) = 36.4 (0.48 (lambda/500)^-4 + 0.52 (lambda/500)^-0.22) cm^-1,
//   g = 0.62 + 0.29e-3 lambda, mu_s = mu_s' / (1 - g).
// White walks (the bake's workload: 35 thicknesses 10-350 um) and one analog tone, at 550 nm
// (mu_a_min ~ 1 /cm) and 1000 nm (mu_a_min ~ 0.3 /cm), on 1 and 2 OpenMP threads.
// Counters: events_per_s_per_core (scattering events / wall second / thread), events_per_cpu_s
// (scattering events / process CPU second, i.e. per busy core), walks_per_s (wall). The analog/white cost ratio per table node is
//   (analog walks_per_s)^-1 / ((white walks_per_s)^-1 / tones per wavelength).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <cmath>
#include <ctime>
#include <vector>

#include "mc/analog.h"
#include "mc/white.h"

namespace {

using namespace skinspace::mc;

struct Setting {
    double wavelength_nm, mu_a_min, mu_a_epi, mu_a_derm;
};

// Absorption roughly of a light-to-medium tone (MODEL.md chromophores), with mu_a_min the
// least absorbing tone of a table at that wavelength.
const Setting kSettings[] = {{550, 1.0, 5.0, 2.0}, {1000, 0.3, 1.0, 0.3}};

Medium skin_medium(double wavelength_nm) {
    const double x = wavelength_nm / 500.0;
    const double mu_s_reduced = 36.4 * (0.48 * std::pow(x, -4.0) + 0.52 * std::pow(x, -0.22));
    Medium m;
    m.g = 0.62 + 0.29e-3 * wavelength_nm;
    m.mu_s_per_cm = mu_s_reduced / (1.0 - m.g);
    m.n_inside = 1.4;
    m.boundary = Boundary::IndexMatched;
    return m;
}

std::vector<double> bake_thicknesses() {
    std::vector<double> t;
    for (int um = 10; um <= 350; um += 10) t.push_back(um * 1e-4);
    return t;
}

constexpr uint64_t kWalks = 16 * kWalksPerBatch;

// Process CPU seconds (all threads): a per-core rate that a loaded machine distorts less than
// wall time does.
double process_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void report(benchmark::State& state, uint64_t events, uint64_t walks, int threads, double cpu_s) {
    state.counters["events_per_cpu_s"] = static_cast<double>(events) / cpu_s;
    state.counters["events_per_s_per_core"] =
        benchmark::Counter(static_cast<double>(events) / threads, benchmark::Counter::kIsRate);
    state.counters["walks_per_s"] =
        benchmark::Counter(static_cast<double>(walks), benchmark::Counter::kIsRate);
    state.counters["events_per_walk"] = static_cast<double>(events) / static_cast<double>(walks);
}

void BM_white(benchmark::State& state) {
    const Setting& s = kSettings[state.range(0)];
    const int threads = static_cast<int>(state.range(1));
    omp_set_num_threads(threads);
    const Medium m = skin_medium(s.wavelength_nm);
    const std::vector<double> t = bake_thicknesses();
    uint64_t events = 0, walks = 0, seed = 1;
    const double cpu0 = process_cpu_s();
    for (auto _ : state) {
        const WhiteWalks w = trace_white(m, t, s.mu_a_min, kWalks, seed++, 0);
        benchmark::DoNotOptimize(w.weight.data());
        events += w.scatter_events;
        walks += w.walks_launched;
    }
    state.SetLabel(std::to_string(static_cast<int>(s.wavelength_nm)) + " nm");
    report(state, events, walks, threads, process_cpu_s() - cpu0);
}

void BM_analog(benchmark::State& state) {
    const Setting& s = kSettings[state.range(0)];
    const int threads = static_cast<int>(state.range(1));
    omp_set_num_threads(threads);
    const Medium m = skin_medium(s.wavelength_nm);
    uint64_t events = 0, walks = 0, seed = 1;
    const double cpu0 = process_cpu_s();
    for (auto _ : state) {
        const Estimate e = simulate_analog(m, 100e-4, s.mu_a_epi, s.mu_a_derm, kWalks, seed++, 0);
        benchmark::DoNotOptimize(e.R);
        events += e.scatter_events;
        walks += e.walks;
    }
    state.SetLabel(std::to_string(static_cast<int>(s.wavelength_nm)) + " nm");
    report(state, events, walks, threads, process_cpu_s() - cpu0);
}

// Args: {setting index (0: 550 nm, 1: 1000 nm), threads}.
BENCHMARK(BM_white)->ArgsProduct({{0, 1}, {1, 2}})->UseRealTime()->Unit(benchmark::kMillisecond);
BENCHMARK(BM_analog)->ArgsProduct({{0, 1}, {1, 2}})->UseRealTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
