#pragma once
// Pieces shared by the analog and white walk loops (internal to src/mc). Hot-path helpers:
// inline, no checks (the run validated its Medium).
#include <algorithm>
#include <cmath>

#include "mc/medium.h"
#include "mc/rng.h"
#include "mc/sampling.h"

namespace skinspace::mc::detail {

// Initial depth cosine of a walk. Cosine launch: uz = sqrt(u) is the z component of
// sample_cosine_inward(u, .); the azimuth is irrelevant for laterally integrated tallies.
inline double launch_uz(Launch launch, Rng& rng) {
    return launch == Launch::Normal ? 1.0 : std::sqrt(rng.uniform());
}

// New depth cosine after one HG scattering event.
inline double scatter(double uz, const HgSampler& hg, Rng& rng) {
    const double cos_theta = hg(rng.uniform());
    // cos(phi) for phi uniform in [0, 2 pi) has the same law as cos(pi u), u in [0, 1).
    const double cos_phi = cos_pi(rng.uniform());
    return scatter_uz(uz, cos_theta, cos_phi);
}

// At a surface with incidence cosine |uz|: true if the walk is reflected back inside.
inline bool reflects(const Medium& m, double uz, Rng& rng) {
    if (m.boundary == Boundary::IndexMatched) return false;
    const double r = fresnel_reflectance(m.n_inside, m.n_outside, std::abs(uz));
    return r > 0.0 && rng.uniform() < r;
}

// Per-batch sums of one per-walk tally x (0 for walks that did not contribute).
struct Moments {
    double sum = 0, sum_sqr = 0;
    void add(double x) { sum += x; sum_sqr += x * x; }
    void merge(const Moments& o) { sum += o.sum; sum_sqr += o.sum_sqr; }
};

// Mean and its standard error over n walks from the sums.
inline void mean_and_stderr(const Moments& m, double n, double& mean, double& stderr_out) {
    mean = m.sum / n;
    const double var = n > 1 ? std::max(0.0, (m.sum_sqr / n - mean * mean) * n / (n - 1)) : 0.0;
    stderr_out = std::sqrt(var / n);
}

}  // namespace skinspace::mc::detail
