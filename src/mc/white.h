#pragma once
// White Monte Carlo (Alerstam, Andersson-Engels & Svensson 2008, doi:10.1117/1.2950319):
// walks are traced once without absorption and reweighted for any absorption afterwards.
// Since both layers share n and scattering (MODEL.md), a walk's trajectory does not depend on
// the epidermis thickness either, so one set of walks serves every (thickness, mu_a,epi,
// mu_a,derm): a walk leaving the top with weight w, total path L and path L_epi(t) at depth < t
// contributes w * exp(-mu_a,epi L_epi(t) - mu_a,derm (L - L_epi(t))) to R, per launched walk.
//
// Cut-off. The caller passes mu_a_min_per_cm, the smallest absorption coefficient (either layer)
// of any tone the walks will be reweighted for. A walk's contribution to every such tone is
// bounded by b = w * exp(-mu_a_min * L); once b < WalkLimits::white_roulette_threshold
// (default kWhiteRouletteThreshold = 0.05; medium.h has its measured noise cost) the walk plays
// Russian roulette (survives with probability kRouletteSurvival, w /= that probability). Roulette
// preserves the expected weight, so the estimate is unbiased for every tone; tones with
// mu_a < mu_a_min are still unbiased but get a larger variance. mu_a_min = 0 disables roulette.
//
// Safety cap and its bias bound. A walk reaching WalkLimits::max_events_per_walk is dropped and
// counted in walks_capped; its lost contribution to any tone with mu_a >= mu_a_min is at most
// its b at the cap (its future contribution is w exp(-mu_a L_exit) <= b in expectation).
// WhiteWalks::capped_bound_sum / walks_launched therefore bounds the absolute bias of every such
// tone's R (and T). Since b <= 1 always and b <= threshold / kRouletteSurvival (0.5 at the
// default) once a walk has played roulette, a walk capped after its first roulette adds at most
// that / walks_launched to the bound; with mu_a_min > 0 and the default cap a walk would have to survive thousands of roulettes
// (probability 0.1 each) to reach it, so walks_capped is 0 in practice. With mu_a_min = 0 the
// bound equals the capped fraction and, index-matched and semi-infinite,
// R(mu_a = 0) = 1 - walks_capped / walks_launched exactly.
//
// Fresnel exits reflect with probability R_Fresnel (weights stay 1 unless roulette raised them).
// Output: exited walks in batch order, within a batch in the order they end (white_lanes.h:
// the kernel traces 8 walks side by side), deterministic for any thread count and any vector
// width; float storage. Thread-safe (no shared state); runs on omp_get_max_threads() threads.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "mc/medium.h"

namespace skinspace::mc {

struct WhiteWalks {
    std::vector<double> thickness_cm;   // K sorted epidermis thicknesses (as given)
    uint64_t walks_launched = 0;
    uint64_t walks_capped = 0;          // dropped by the safety cap
    double capped_bound_sum = 0;        // sum of b = w exp(-mu_a_min L) of capped walks
    double mu_a_min_per_cm = 0;         // as given (the roulette bound)
    uint64_t scatter_events = 0;        // total over all walks (cost accounting)
    // Walks that left through the top face (reflected):
    std::vector<float> weight;          // per exited walk (1 unless roulette raised it)
    std::vector<float> path_total_cm;   // per exited walk
    std::vector<float> path_epi_cm;     // [walk * K + k]: length at depth < thickness_cm[k]
    // Walks that left through the bottom face of a finite slab (empty when semi-infinite):
    std::vector<float> transmitted_weight;
    std::vector<float> transmitted_path_total_cm;
    std::vector<float> transmitted_path_epi_cm;  // [walk * K + k]

    size_t thickness_count() const { return thickness_cm.size(); }
    size_t reflected_count() const { return weight.size(); }
};

// thickness_cm: non-empty, finite, >= 0, non-decreasing; mu_a_min_per_cm >= 0 finite;
// walks >= 1. Throws std::invalid_argument naming the offending value (and index) otherwise.
WhiteWalks trace_white(const Medium& medium, const std::vector<double>& thickness_cm,
                       double mu_a_min_per_cm, uint64_t walks, uint64_t seed, uint64_t stream,
                       const WalkLimits& limits = {});

// One tone's R (and T for slabs) with standard errors, from the per-walk contributions.
// k < thickness_count(), mu_a >= 0 finite, else std::invalid_argument. The caller is
// responsible for mu_a >= walks.mu_a_min_per_cm (otherwise unbiased but noisier).
Estimate reweight_white(const WhiteWalks& walks, size_t k, double mu_a_epi_per_cm,
                        double mu_a_derm_per_cm);

}  // namespace skinspace::mc
