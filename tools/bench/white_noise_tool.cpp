// Noise and cost of the white walks per tone, for choosing the roulette threshold (a shortcut
// with no bias and some variance): for each wavelength of the default bake and each threshold,
// traces the walks the bake traces (all the config's thicknesses, mu_a_min of its grid) and
// reweights them to three tones of the grid at the middle thickness:
//   light: least absorbing epidermis and dermis (the tone the roulette bound is set by),
//   typical: median epidermal and median dermal absorption,
//   dark: most absorbing epidermis, median dermis.
// Prints R, the per-walk variance N * stderr^2 of the reflectance estimator, scattering events
// per walk, and the efficiency 1 / (variance * events) relative to the first threshold (> 1:
// the threshold gives the same noise for less work).
// Usage: white_noise_tool [--config config/default.toml] [--walks N] [--seed S]
//                         [--thresholds 1e-4,1e-2,...] [wavelengths...]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include "bake/bake_config.h"
#include "core/paths.h"
#include "mc/white.h"
#include "physics/skin_optics.h"

using namespace skinspace;

int main(int argc, char** argv) {
    std::string config = config_dir() + "/default.toml";
    unsigned long long walks = 200000, seed = 777;
    std::vector<double> thresholds = {1e-4}, wl;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--config") && i + 1 < argc) config = argv[++i];
        else if (!std::strcmp(argv[i], "--walks") && i + 1 < argc) walks = std::strtoull(argv[++i], nullptr, 10);
        else if (!std::strcmp(argv[i], "--seed") && i + 1 < argc) seed = std::strtoull(argv[++i], nullptr, 10);
        else if (!std::strcmp(argv[i], "--thresholds") && i + 1 < argc) {
            thresholds.clear();
            std::stringstream ss(argv[++i]);
            for (std::string item; std::getline(ss, item, ',');) thresholds.push_back(std::atof(item.c_str()));
        } else wl.push_back(std::atof(argv[i]));
    }
    if (wl.empty()) wl = {450, 550, 650, 800, 1000};
    BakeConfig c = load_bake_config(config);
    SkinOptics optics(c.model);
    const Grid& g = c.grid;
    std::vector<double> thickness_cm;
    for (double t : g.axes[4].values()) thickness_cm.push_back(t * 1e-4);
    const size_t k_mid = thickness_cm.size() / 2;
    std::printf("config %s, %llu walks, seed %llu, tones at thickness %.4g um\n", config.c_str(), walks, seed,
                thickness_cm[k_mid] * 1e4);
    std::printf("wavelength_nm,threshold,events_per_walk,tone,mu_a_epi,mu_a_derm,R,R_stderr,var_per_walk,"
                "efficiency_vs_first\n");
    for (double l : wl) {
        std::vector<double> epi, derm;
        for (double m : g.axes[0].values())
            for (double p : g.axes[1].values()) epi.push_back(optics.mu_a_epidermis_per_cm(m, p, l));
        for (double b : g.axes[2].values())
            for (double o : g.axes[3].values()) derm.push_back(optics.mu_a_dermis_per_cm(b, o, l));
        std::sort(epi.begin(), epi.end());
        std::sort(derm.begin(), derm.end());
        const double mu_min = std::min(epi.front(), derm.front());
        const double tones[3][2] = {{epi.front(), derm.front()},
                                    {epi[epi.size() / 2], derm[derm.size() / 2]},
                                    {epi.back(), derm[derm.size() / 2]}};
        const char* names[3] = {"light", "typical", "dark"};
        mc::Medium m;
        m.mu_s_per_cm = optics.mu_s_per_cm(l);
        m.g = optics.g(l);
        m.n_inside = c.model.refractive_index;
        double first_cost[3] = {0, 0, 0};
        for (size_t ti = 0; ti < thresholds.size(); ++ti) {
            mc::WalkLimits limits;
            limits.white_roulette_threshold = thresholds[ti];
            const mc::WhiteWalks w = mc::trace_white(m, thickness_cm, mu_min, walks, seed, uint64_t(l * 1000), limits);
            const double events = double(w.scatter_events) / double(walks);
            for (int t = 0; t < 3; ++t) {
                const mc::Estimate e = mc::reweight_white(w, k_mid, tones[t][0], tones[t][1]);
                const double var = e.R_stderr * e.R_stderr * double(walks);
                const double cost = var * events;
                if (ti == 0) first_cost[t] = cost;
                std::printf("%g,%g,%.1f,%s,%.4g,%.4g,%.6f,%.2e,%.5f,%.3f\n", l, thresholds[ti], events, names[t],
                            tones[t][0], tones[t][1], e.R, e.R_stderr, var, first_cost[t] / cost);
            }
        }
    }
    return 0;
}
