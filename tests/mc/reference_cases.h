#pragma once
// Reference cases for both estimators (src/mc/analog.h, src/mc/white.h), shared by the fast
// suite (reference_test.cpp, few walks) and the slow suite (reference_slowtest.cpp, 1e6 walks).
//
// (a)-(c): adding-doubling values for a walk launched just inside the surface with a cosine
// law, Fresnel exit n = 1.4 -> 1 (no entry loss); good to ~2e-4.
// (d): matched slab, albedo 0.9, optical thickness 2, g 0.75, normal incidence; van de Hulst,
// "Multiple Light Scattering" (1980), Table 35 / also MCML's validation (Wang et al. 1995):
// R_d 0.09739, T_t 0.66096 (T_t includes the unscattered part exp(-2) = 0.1353).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "mc/analog.h"
#include "mc/white.h"

namespace skinspace::mc::reference {

// The references' own accuracy, added linearly to kSigma standard errors.
constexpr double kReferenceAccuracy = 2e-4;

struct Case {
    const char* name;
    Medium medium;
    double epi_thickness_cm, mu_a_epi, mu_a_derm;
    double R, T;  // T < 0: not a slab
};

inline Medium skin_like(double mu_s, double g) {
    Medium m;
    m.mu_s_per_cm = mu_s;
    m.g = g;
    m.n_inside = 1.4;
    m.boundary = Boundary::Fresnel;
    return m;
}

inline Medium vdh_slab() {
    Medium m;
    m.mu_s_per_cm = 9.0;
    m.g = 0.75;
    m.n_inside = 1.0;
    m.boundary = Boundary::IndexMatched;
    m.launch = Launch::Normal;
    m.slab_thickness_cm = 0.2;
    return m;
}

inline std::vector<Case> cases() {
    return {
        {"a_semi_infinite_g09", skin_like(100, 0.9), 0.0, 1.0, 1.0, 0.29663, -1},
        {"b_semi_infinite_g075", skin_like(100, 0.75), 0.0, 0.1, 0.1, 0.755841, -1},
        {"c_two_layer", skin_like(150, 0.77), 0.01, 20.0, 0.5, 0.230740, -1},
        {"d_van_de_hulst_slab", vdh_slab(), 0.0, 1.0, 1.0, 0.09739, 0.66096},
    };
}

inline void expect_matches(const Case& c, const Estimate& e, const char* estimator, double kSigma) {
    EXPECT_NEAR(e.R, c.R, kSigma * e.R_stderr + kReferenceAccuracy)
        << c.name << " " << estimator << ": R = " << e.R << " +- " << e.R_stderr;
    if (c.T >= 0) {
        EXPECT_NEAR(e.T, c.T, kSigma * e.T_stderr + kReferenceAccuracy)
            << c.name << " " << estimator << ": T = " << e.T << " +- " << e.T_stderr;
    }
    EXPECT_EQ(e.walks_capped, 0u) << c.name;
    std::printf("  %-22s %-6s R = %.5f +- %.5f (ref %.6f)", c.name, estimator, e.R, e.R_stderr, c.R);
    if (c.T >= 0) std::printf("  T = %.5f +- %.5f (ref %.5f)", e.T, e.T_stderr, c.T);
    std::printf("\n");
}

inline void check_analog(uint64_t walks, double kSigma, uint64_t first_stream) {
    uint64_t stream = first_stream;
    for (const Case& c : cases())
        expect_matches(c, simulate_analog(c.medium, c.epi_thickness_cm, c.mu_a_epi, c.mu_a_derm, walks, 1, stream++),
                       "analog", kSigma);
}

inline void check_white(uint64_t walks, double kSigma, uint64_t first_stream) {
    uint64_t stream = first_stream;
    for (const Case& c : cases()) {
        // Thickness list around the case's thickness exercises the multi-thickness tally.
        const std::vector<double> t = {0.0, c.epi_thickness_cm, c.epi_thickness_cm + 0.003};
        const WhiteWalks w = trace_white(c.medium, t, std::min(c.mu_a_epi, c.mu_a_derm), walks, 1, stream++);
        expect_matches(c, reweight_white(w, 1, c.mu_a_epi, c.mu_a_derm), "white", kSigma);
    }
}

}  // namespace skinspace::mc::reference
