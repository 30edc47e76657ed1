#include "mc/analog.h"

#include <limits>
#include <vector>

#include "mc/batching.h"
#include "mc/walk_common.h"

namespace skinspace::mc {

namespace {

struct BatchTally {
    detail::Moments reflected, transmitted;
    uint64_t capped = 0;
    double capped_weight = 0;
    uint64_t events = 0;
};

// Layer 0 = epidermis [0, z_epi_bottom], layer 1 = dermis [t, d]. Precomputed per run.
struct Layers {
    double mu_t[2];
    double albedo[2];
    double top[2];            // upper boundary depth of each layer
    double bottom[2];         // lower boundary depth of each layer
    bool bottom_is_surface[2];
    bool has_dermis;
};

Layers make_layers(const Medium& m, double t, double mu_a_epi, double mu_a_derm) {
    Layers L{};
    const double d = m.slab_thickness_cm;
    L.mu_t[0] = mu_a_epi + m.mu_s_per_cm;
    L.mu_t[1] = mu_a_derm + m.mu_s_per_cm;
    L.albedo[0] = m.mu_s_per_cm / L.mu_t[0];
    L.albedo[1] = m.mu_s_per_cm / L.mu_t[1];
    L.has_dermis = t < d;
    L.top[0] = 0.0;
    L.bottom[0] = L.has_dermis ? t : d;
    L.bottom_is_surface[0] = !L.has_dermis;
    L.top[1] = t;
    L.bottom[1] = d;
    L.bottom_is_surface[1] = true;
    return L;
}

}  // namespace

Estimate simulate_analog(const Medium& m, double t, double mu_a_epi, double mu_a_derm,
                         uint64_t walks, uint64_t seed, uint64_t stream, const WalkLimits& limits) {
    validate(m);
    require_non_negative_finite(t, "epi_thickness_cm");
    require_non_negative_finite(mu_a_epi, "mu_a_epi_per_cm");
    require_non_negative_finite(mu_a_derm, "mu_a_derm_per_cm");
    require_walks(walks);

    const Layers L = make_layers(m, t, mu_a_epi, mu_a_derm);
    const HgSampler hg(m.g);
    const uint64_t max_events = limits.max_events_per_walk;
    std::vector<BatchTally> slots(batch_count(walks));

    for_each_batch(walks, [&](uint64_t b, uint64_t, uint64_t count) {
        Rng rng(seed, stream, b);
        BatchTally tally;
        for (uint64_t i = 0; i < count; ++i) {
            double z = 0.0, uz = detail::launch_uz(m.launch, rng), w = 1.0;
            int layer = 0;
            uint64_t events = 0;
            double x_r = 0.0, x_t = 0.0;
            for (;;) {
                // One free flight, possibly through the interface and off surfaces.
                double tau = -std::log(rng.uniform_open0());
                bool left = false;
                for (;;) {
                    const double s = tau / L.mu_t[layer];
                    double dist_b = std::numeric_limits<double>::infinity();
                    if (uz > 0.0) dist_b = (L.bottom[layer] - z) / uz;
                    else if (uz < 0.0) dist_b = (L.top[layer] - z) / uz;
                    if (s < dist_b) {
                        z += uz * s;
                        break;
                    }
                    tau -= dist_b * L.mu_t[layer];
                    if (tau < 0.0) tau = 0.0;
                    if (uz > 0.0) {
                        z = L.bottom[layer];
                        if (!L.bottom_is_surface[layer]) { layer = 1; continue; }
                        if (detail::reflects(m, uz, rng)) { uz = -uz; continue; }
                        x_t = w;
                    } else {
                        z = L.top[layer];
                        if (layer == 1) { layer = 0; continue; }
                        if (detail::reflects(m, uz, rng)) { uz = -uz; continue; }
                        x_r = w;
                    }
                    left = true;
                    break;
                }
                if (left) break;
                w *= L.albedo[layer];
                if (w < kRouletteThreshold) {
                    if (rng.uniform() >= kRouletteSurvival) break;
                    w /= kRouletteSurvival;
                }
                if (++events >= max_events) {
                    ++tally.capped;
                    tally.capped_weight += w;
                    break;
                }
                uz = detail::scatter(uz, hg, rng);
            }
            tally.reflected.add(x_r);
            tally.transmitted.add(x_t);
            tally.events += events;
        }
        slots[b] = tally;
    });

    BatchTally total;
    for (const BatchTally& s : slots) {
        total.reflected.merge(s.reflected);
        total.transmitted.merge(s.transmitted);
        total.capped += s.capped;
        total.capped_weight += s.capped_weight;
        total.events += s.events;
    }
    Estimate e;
    const double n = static_cast<double>(walks);
    detail::mean_and_stderr(total.reflected, n, e.R, e.R_stderr);
    detail::mean_and_stderr(total.transmitted, n, e.T, e.T_stderr);
    e.walks = walks;
    e.walks_capped = total.capped;
    e.R_cap_bias_bound = total.capped_weight / n;
    e.scatter_events = total.events;
    return e;
}

}  // namespace skinspace::mc
