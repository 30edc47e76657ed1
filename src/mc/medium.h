#pragma once
// The medium the walks run in, the run limits, and the result of a single-tone estimate.
//
// Geometry (MODEL.md): epidermis z in [0, t], dermis z > t (semi-infinite unless a finite slab
// thickness d is given, for reference tests). Both layers share the refractive index and the
// scattering (mu_s, HG g); only absorption differs. Laterally infinite; all tallies are
// integrated over the surface, so walks track depth z and depth cosine uz only.
// Units: cm and cm^-1 throughout.
#include <cmath>
#include <cstdint>

namespace skinspace::mc {

// Walks per batch. Part of the determinism contract: a batch is the unit of RNG seeding and of
// work hand-out, so changing this changes every result (not its distribution).
inline constexpr uint64_t kWalksPerBatch = 4096;

// Russian roulette (both estimators): when a walk's weight bound falls below the threshold it
// survives with probability kRouletteSurvival and its weight is divided by that probability.
// Unbiased for any threshold; 1e-4 keeps the variance added by roulette negligible.
inline constexpr double kRouletteThreshold = 1e-4;
inline constexpr double kRouletteSurvival = 0.1;
// White walks play roulette on a bound of their contribution to the least-absorbing tone
// (white.h), not on a weight, and there a much higher threshold costs almost no variance:
// measured with tools/bench/white_noise_tool (default table's grid, 3e5 walks, 450/700/1000 nm,
// two seeds), 0.05 instead of 1e-4 takes 1.8x fewer scattering events per walk and changes the
// per-walk variance of R by <= +0.5 % for the least-absorbing tone and within the sampling noise
// (~1 %) for typical and dark tones; 0.1 would take 2.0x fewer at +1 %, 0.5 3.7x fewer at
// about twice the variance of the least-absorbing tone.
inline constexpr double kWhiteRouletteThreshold = 0.05;

enum class Boundary {
    IndexMatched,  // a walk reaching a surface leaves
    Fresnel,       // unpolarised Fresnel reflectance n_inside -> n_outside; reflected with that
                   // probability (the walk keeps its weight), else leaves
};

enum class Launch {
    Cosine,  // cosine-weighted inward direction at z = 0 (default; MODEL.md)
    Normal,  // straight down (uz = 1), for reference tests
};

struct Medium {
    double mu_s_per_cm = 0;   // scattering coefficient, > 0, both layers
    double g = 0;             // HG anisotropy, in (-1, 1), both layers
    double n_inside = 1.4;    // refractive index of the tissue, > 0
    double n_outside = 1.0;   // refractive index outside (both faces of a slab), > 0
    Boundary boundary = Boundary::IndexMatched;  // applies to the top (and slab bottom) face
    Launch launch = Launch::Cosine;
    double slab_thickness_cm = INFINITY;  // total thickness d > 0; INFINITY = semi-infinite
};

// Safety cap on the scattering events of one walk. A walk that reaches it is dropped (counted
// in walks_capped). Under absorption, roulette ends walks long before the default cap (at
// 1000 nm skin settings a walk reaches the roulette threshold after ~6e3 events and then
// survives each further ~1.5e3 events with probability 0.1), so the cap only matters for
// absorption-free runs; each estimator reports an upper bound of the bias the cap introduced.
struct WalkLimits {
    uint64_t max_events_per_walk = 10'000'000;
    // White walks only: the roulette threshold on the weight bound w exp(-mu_a_min L) (white.h),
    // in (0, 1). Unbiased for any value; a larger one ends walks sooner at some added variance.
    double white_roulette_threshold = kWhiteRouletteThreshold;
};

// One tone's estimate. R: diffuse reflectance (weight leaving the top face per launched walk);
// T: total transmission through a finite slab (incl. unscattered), 0 for semi-infinite media.
// Standard errors from the per-walk tallies: sqrt(var / walks).
struct Estimate {
    double R = 0, R_stderr = 0;
    double T = 0, T_stderr = 0;
    uint64_t walks = 0;          // launched
    uint64_t walks_capped = 0;   // dropped by WalkLimits (analog: their weight is at most
                                 // R_cap_bias_bound * walks in total)
    double R_cap_bias_bound = 0; // upper bound of |bias| of R (and of T) from the cap
    uint64_t scatter_events = 0; // total over all walks (for cost accounting)
};

// Throws std::invalid_argument naming the value and its valid range for: mu_s <= 0 or not
// finite, g outside (-1, 1), n_inside or n_outside <= 0 or not finite, slab thickness <= 0 or
// NaN.
void validate(const Medium& medium);

// Shared argument checks (throw std::invalid_argument naming `what`, the value and the range).
void require_non_negative_finite(double value, const char* what);
void require_walks(uint64_t walks);

}  // namespace skinspace::mc
