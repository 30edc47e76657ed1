#pragma once
// The reflectance spectrum of ONE tone by Monte Carlo, with either estimator:
//   white  - scattering-only walks reweighted by exp(-mu_a,epi L_epi - mu_a,derm L_derm)
//            (what the bake does for every node at once);
//   analog - absorption applied along the walk (MCML-style), the independent reference.
// Walk streams are keyed by (seed, wavelength in pm), as in the bake, so `simulate --estimator
// white` at a table node reproduces the table's value for the same seed and walks.
// Thread-safe; each wavelength runs on all OpenMP threads.
#include <string>
#include <vector>

#include "mc/medium.h"
#include "physics/skin_optics.h"

namespace skinspace {

enum class Estimator { White, Analog };
Estimator parse_estimator(const std::string& name);  // "white" | "analog"

struct ToneSimulation {
    std::vector<double> wavelengths_nm;
    std::vector<mc::Estimate> estimates;  // one per wavelength
};

ToneSimulation simulate_tone(const SkinOptics& optics, const SkinParams& params,
                             const std::vector<double>& wavelengths_nm, uint64_t walks,
                             Estimator estimator, ExitBoundary boundary, uint64_t seed);

}  // namespace skinspace
