// Measures what the default bake costs, per wavelength, and what the analog estimator would
// cost for the same nodes and walks:
//   white walks (trace), reweighting to every node of the grid, analog for ONE tone;
//   ratio = analog_one_tone * nodes / (white + reweight).
// Usage: bake_cost_tool [--config config/default.toml] [--walks N] [--repeats 3] [wavelengths...]
// Prints medians over the repeats; the projection sums per-wavelength medians linearly
// interpolated over the config's wavelength list. Wall time is what a quiet machine shows; on
// a shared machine the process CPU seconds (all threads) are the steadier figure, so the tool
// also projects CPU seconds / threads (= wall on that many otherwise idle cores, if the
// threads scale perfectly; they do within a few % for 2 threads: batches and thicknesses are
// independent).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <omp.h>
#include <string>
#include <vector>

#include "core/paths.h"
#include "mc/analog.h"
#include "mc/white.h"
#include "physics/skin_optics.h"
#include "bake/bake.h"
#include "bake/path_reweight.h"

using namespace skinspace;
using clk = std::chrono::steady_clock;

// Process CPU seconds, all threads.
static double process_cpu_s() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

static double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

int main(int argc, char** argv) {
    std::string config = config_dir() + "/default.toml";
    unsigned long long walks = 0;
    int repeats = 3;
    std::vector<double> wl;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--config") && i + 1 < argc) config = argv[++i];
        else if (!std::strcmp(argv[i], "--walks") && i + 1 < argc) walks = std::strtoull(argv[++i], nullptr, 10);
        else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc) repeats = std::atoi(argv[++i]);
        else wl.push_back(std::atof(argv[i]));
    }
    if (wl.empty()) wl = {380, 550, 700, 850, 1000};
    BakeConfig c = load_bake_config(config);
    if (walks) c.walks_per_wavelength = walks;
    SkinOptics optics(c.model);
    const Grid& g = c.grid;
    std::vector<double> thickness_cm;
    for (double t : g.axes[4].values()) thickness_cm.push_back(t * 1e-4);
    std::printf("config %s: %zu nodes, %zu wavelengths, %llu walks/wavelength, %d threads\n", config.c_str(),
                g.node_count(), c.wavelengths_nm.size(), c.walks_per_wavelength, omp_get_max_threads());
    std::printf("wavelength_nm,white_trace_s,reweight_s,events_per_s_per_core,analog_one_tone_s,analog_over_white_ratio,"
                "white_trace_cpu_s,reweight_cpu_s,events_per_cpu_s\n");
    std::vector<double> per_wl, per_wl_cpu;
    for (double l : wl) {
        std::vector<double> epi, derm;
        auto vm = g.axes[0].values(), phi = g.axes[1].values(), vb = g.axes[2].values(), s = g.axes[3].values();
        for (double m : vm)
            for (double p : phi) epi.push_back(optics.mu_a_epidermis_per_cm(m, p, l));
        for (double b : vb)
            for (double o : s) derm.push_back(optics.mu_a_dermis_per_cm(b, o, l));
        double mu_min = std::min(*std::min_element(epi.begin(), epi.end()), *std::min_element(derm.begin(), derm.end()));
        mc::Medium m;
        m.mu_s_per_cm = optics.mu_s_per_cm(l);
        m.g = optics.g(l);
        std::vector<double> tw, tr, ta, cw, cr;
        double events = 0;
        for (int r = 0; r < repeats; ++r) {
            const double c0 = process_cpu_s();
            auto t0 = clk::now();
            mc::WhiteWalks w = mc::trace_white(m, thickness_cm, mu_min, c.walks_per_wavelength, c.seed, 1 + r);
            auto t1 = clk::now();
            const double c1 = process_cpu_s();
            long K = long(thickness_cm.size());
#pragma omp parallel for schedule(dynamic, 1)
            for (long k = 0; k < K; ++k) {
                ExitedWalks v{w.walks_launched, w.weight.data(), w.path_total_cm.data(), w.path_epi_cm.data() + k,
                              size_t(K), w.reflected_count()};
                reweight_grid(v, epi, derm);
            }
            auto t2 = clk::now();
            const double c2 = process_cpu_s();
            cw.push_back(c1 - c0);
            cr.push_back(c2 - c1);
            // A typical tone (median node) traced with absorption.
            double ae = epi[epi.size() / 2], ad = derm[derm.size() / 2];
            mc::simulate_analog(m, thickness_cm[thickness_cm.size() / 2], ae, ad, c.walks_per_wavelength, c.seed, 7 + r);
            auto t3 = clk::now();
            tw.push_back(std::chrono::duration<double>(t1 - t0).count());
            tr.push_back(std::chrono::duration<double>(t2 - t1).count());
            ta.push_back(std::chrono::duration<double>(t3 - t2).count());
            events = double(w.scatter_events);
        }
        double white = median(tw), rew = median(tr), analog = median(ta);
        const double white_cpu = median(cw), rew_cpu = median(cr);
        std::printf("%g,%.3f,%.3f,%.4g,%.3f,%.4g,%.3f,%.3f,%.4g\n", l, white, rew, events / white / omp_get_max_threads(),
                    analog, analog * double(g.node_count()) / (white + rew), white_cpu, rew_cpu, events / white_cpu);
        per_wl.push_back(white + rew);
        per_wl_cpu.push_back((white_cpu + rew_cpu) / omp_get_max_threads());
    }
    // Projection over the config's wavelengths (piecewise-linear in the measured points).
    auto project = [&](const std::vector<double>& per) {
        double total = 0;
        for (double l : c.wavelengths_nm) {
            size_t i = 0;
            while (i + 2 < wl.size() && l > wl[i + 1]) ++i;
            double f = wl.size() > 1 ? std::clamp((l - wl[i]) / (wl[i + 1] - wl[i]), 0.0, 1.0) : 0.0;
            total += per[i] + f * ((wl.size() > 1 ? per[i + 1] : per[i]) - per[i]);
        }
        return total;
    };
    const double total = project(per_wl), total_cpu = project(per_wl_cpu);
    std::printf("projected Monte Carlo + reweighting for the whole bake: %.0f s (%.1f min)\n", total, total / 60);
    std::printf("projected from CPU time, on %d idle cores: %.0f s (%.1f min)\n", omp_get_max_threads(), total_cpu,
                total_cpu / 60);
    return 0;
}
