#pragma once
// Reweighting scattering-only ("white") walks to every tone of a grid at once.
//
// A walk that exits after path lengths (L_e, L_d) in epidermis and dermis contributes
// w exp(-a L_e - b L_d) to the reflectance of a tone with layer absorptions (a, b) [cm^-1].
// For a grid of n_e epidermal absorptions a_i and n_d dermal absorptions b_j, looping over
// every tone and every walk costs n_e n_d N (1e10 per wavelength and thickness for the default
// table). Instead the walks are binned in (L_e, L_d) on a fine logarithmic lattice (ratio
// kBinRatio), and the exponential is expanded to second order around fixed bin centres c:
//   sum_w w e^{-a L_e - b L_d} = sum_bins e^{-a c_e - b c_d} sum_{w in bin} w e^{-a de - b dd}
//     ~= sum_bins e^{-a c_e} e^{-b c_d} [M00 - a M10 - b M01 + a^2 M20/2 + a b M11 + b^2 M02/2]
// with M_pq = sum w de^p dd^q. Each term factorises, so R = sum_pq E_p M_pq D_q^T: small dense
// products (n_e x B)(B x B)(B x n_d) with B ~ 300 bins instead of N ~ 1e6 walks.
//
// Error of the expansion: the third-order remainder, at most (a |de| + b |dd|)^3/6 relative
// per bin, with |de| <= (kBinRatio - 1) L_e / 2; since the bin's weight carries e^{-(a L_e +
// b L_d)}, the absolute error per unit weight is bounded by max_x x^3 e^{-x} ((r-1)/2)^3 / 6
// = 1.34 * (r-1)^3 / 8 / 6 ~ 3.5e-6 for r = 1.05 (x = 3): far below the Monte Carlo error
// (~1e-3 at 2.5e5 walks). Tests compare it with the exact per-walk sum.
//
// The second moment (for the standard error) is computed the same way with w^2 and doubled
// absorptions. Thread-safety: results are pure functions of the arguments; reweight_grid keeps
// its scratch buffers per thread (thread_local), so concurrent calls from different threads are
// safe; each call runs single-threaded so that results are bitwise independent of the caller's
// thread count.
#include <cstdint>
#include <vector>

#include <Eigen/Dense>

namespace skinspace {

constexpr double kBinRatio = 1.05;       // neighbouring bin edges differ by 5 %
constexpr double kBinFirstEdgeCm = 1e-5; // paths below 0.1 um share bin 0

struct ExitedWalks {      // a view of one thickness' tallies of white walks
    uint64_t launched = 0;             // walks launched (exited or not)
    const float* weight = nullptr;     // per exited walk
    const float* path_total_cm = nullptr;
    const float* path_epi_cm = nullptr;  // element i * stride
    size_t stride = 1;
    size_t count = 0;                  // exited walks
};

struct ReweightResult {
    Eigen::MatrixXd reflectance;  // n_e x n_d: mean reflectance per tone
    Eigen::MatrixXd stderr_;      // n_e x n_d: standard error of that mean
};

// mu_a_epi: the n_e epidermal absorptions, mu_a_derm: the n_d dermal absorptions [cm^-1].
ReweightResult reweight_grid(const ExitedWalks& walks, const std::vector<double>& mu_a_epi_per_cm,
                             const std::vector<double>& mu_a_derm_per_cm);

// The exact per-walk sum for one tone (the oracle of the tests; O(N)).
double reweight_exact(const ExitedWalks& walks, double mu_a_epi_per_cm, double mu_a_derm_per_cm);

}  // namespace skinspace
