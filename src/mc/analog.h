#pragma once
// Analog (one tone per run) Monte Carlo estimator: the reference the white estimator is tested
// against. MCML-style (Wang, Jacques & Zheng 1995, doi:10.1016/0169-2607(95)01640-F):
//  - step lengths sampled in optical depth with the CURRENT layer's mu_t = mu_a + mu_s; a step
//    that reaches the epidermis/dermis interface stops there and spends the remaining optical
//    depth with the other layer's mu_t;
//  - absorb-and-continue (implicit capture): at each interaction weight *= mu_s / mu_t;
//  - Russian roulette once weight < kRouletteThreshold (unbiased);
//  - surfaces per Medium::boundary (Fresnel: probabilistic reflection, the remaining optical
//    depth of the step continues after the reflection).
// Cap: walks reaching WalkLimits::max_events_per_walk are dropped; Estimate::R_cap_bias_bound
// = (sum of their weights) / walks bounds the bias this causes (a walk's future contribution
// cannot exceed its current weight).
//
// Deterministic: identical results for any OpenMP thread count (batching.h). Thread-safe (no
// shared state); runs on omp_get_max_threads() threads.
#include <cstdint>

#include "mc/medium.h"

namespace skinspace::mc {

// epi_thickness_cm >= 0 (may exceed a slab's thickness: then the slab is all epidermis);
// mu_a_* >= 0 finite; walks >= 1. Throws std::invalid_argument (see validate()).
Estimate simulate_analog(const Medium& medium, double epi_thickness_cm, double mu_a_epi_per_cm,
                         double mu_a_derm_per_cm, uint64_t walks, uint64_t seed, uint64_t stream,
                         const WalkLimits& limits = {});

}  // namespace skinspace::mc
