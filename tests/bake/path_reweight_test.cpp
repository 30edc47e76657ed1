// The binned second-order reweighting against its oracle, the exact per-walk sum.
#include "bake/path_reweight.h"

#include <cmath>
#include <gtest/gtest.h>
#include <random>

#include "mc/white.h"

namespace skinspace {
namespace {

// Bound of the expansion error per unit weight (path_reweight.h): ~3.5e-6 for r = 1.05; the
// test allows 1e-5 relative to the total weight per launched walk.
constexpr double kExpansionTol = 1e-5;

TEST(PathReweight, BinnedEqualsExactSumOnRealWalks) {
    mc::Medium m;
    m.mu_s_per_cm = 150;
    m.g = 0.78;
    std::vector<double> t_cm = {0.001, 0.01, 0.035};
    mc::WhiteWalks w = mc::trace_white(m, t_cm, 0.3, 20000, 5, 550000);
    std::vector<double> epi = {0.3, 3, 30, 300, 1500}, derm = {0.3, 1, 10, 100, 1000};
    for (size_t k = 0; k < t_cm.size(); ++k) {
        ExitedWalks v{w.walks_launched, w.weight.data(), w.path_total_cm.data(), w.path_epi_cm.data() + k,
                      t_cm.size(), w.reflected_count()};
        ReweightResult r = reweight_grid(v, epi, derm);
        for (size_t i = 0; i < epi.size(); ++i)
            for (size_t j = 0; j < derm.size(); ++j) {
                double exact = reweight_exact(v, epi[i], derm[j]);
                EXPECT_NEAR(r.reflectance(long(i), long(j)), exact, kExpansionTol)
                    << "k " << k << " mu_a_epi " << epi[i] << " mu_a_derm " << derm[j];
                mc::Estimate e = mc::reweight_white(w, k, epi[i], derm[j]);
                EXPECT_NEAR(r.stderr_(long(i), long(j)), e.R_stderr, 0.02 * e.R_stderr + 1e-7);
            }
    }
}

TEST(PathReweight, BinnedEqualsExactSumOnSyntheticPaths) {
    // Paths spread over 7 decades, including L_d = 0 exactly and very short paths.
    std::mt19937_64 rng(3);
    std::vector<float> wt, total, epi_path;
    for (int i = 0; i < 5000; ++i) {
        double le = std::pow(10.0, std::uniform_real_distribution<double>(-6, 1)(rng));
        double ld = i % 5 == 0 ? 0.0 : std::pow(10.0, std::uniform_real_distribution<double>(-6, 1.5)(rng));
        wt.push_back(i % 7 == 0 ? 10.f : 1.f);
        total.push_back(float(le + ld));
        epi_path.push_back(float(le));
    }
    ExitedWalks v{6000, wt.data(), total.data(), epi_path.data(), 1, wt.size()};
    std::vector<double> a = {0.1, 1, 10, 100, 1000, 5000};
    ReweightResult r = reweight_grid(v, a, a);
    for (size_t i = 0; i < a.size(); ++i)
        for (size_t j = 0; j < a.size(); ++j)
            EXPECT_NEAR(r.reflectance(long(i), long(j)), reweight_exact(v, a[i], a[j]), kExpansionTol * 10)
                << a[i] << " " << a[j];  // weights up to 10 per walk
}

}  // namespace
}  // namespace skinspace
