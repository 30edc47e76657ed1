// ForwardMap batch path against the double reference path on the shipped table
// (lut/default.h5: 20 PCA components, 311 wavelengths), where the float sums are longest.
// Skipped when the table is not there.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <random>

#include "core/paths.h"
#include "forward/forward_map.h"
#include "table/table_io.h"

namespace skinspace {
namespace {

constexpr double kBatchRelTol = 1e-5;  // issue 4

TEST(ForwardBatchDefaultTable, MatchesReferencePath) {
    const std::string path = default_table_path();
    if (!std::filesystem::exists(path)) GTEST_SKIP() << "no table at " << path;
    auto t = std::make_shared<const SkinTable>(read_table(path, TableReadOptions{false}));
    ForwardMap f(t);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> U(-0.1, 1.1);  // ~1/6 of the values out of range
    std::vector<SkinParams> ps(20000);
    for (auto& p : ps) {
        std::array<double, kParamCount> a;
        for (int d = 0; d < kParamCount; ++d) {
            const Axis& ax = t->grid.axes[d];
            a[d] = ax.min + (ax.max - ax.min) * U(rng);
        }
        p = array_to_params(a);
    }
    std::vector<ForwardColor> cs(ps.size());
    f.colors(ps.data(), ps.size(), cs.data());
    double worst_xyz = 0;
    for (size_t i = 0; i < ps.size(); ++i) {
        ForwardColor ref = f.color(ps[i]);
        ASSERT_EQ(cs[i].clamped, ref.clamped) << "item " << i;
        for (int k = 0; k < 3; ++k)
            worst_xyz = std::max(worst_xyz, std::abs(cs[i].xyz[k] / ref.xyz[k] - 1));
        EXPECT_LT((cs[i].lab - ref.lab).norm(), kBatchRelTol * ref.lab.norm()) << "item " << i;
    }
    EXPECT_LT(worst_xyz, kBatchRelTol);
    const size_t n_spectra = 2000, W = t->wavelengths();
    std::vector<float> sp(n_spectra * W);
    f.spectra(ps.data(), n_spectra, sp.data());
    std::vector<double> ref(W);
    double worst_r = 0;
    for (size_t i = 0; i < n_spectra; ++i) {
        f.spectrum(ps[i], ref.data());
        for (size_t l = 0; l < W; ++l) worst_r = std::max(worst_r, std::abs(sp[i * W + l] / ref[l] - 1));
    }
    EXPECT_LT(worst_r, kBatchRelTol);
    std::cout << "worst relative difference: XYZ " << worst_xyz << ", R " << worst_r << "\n";
}

}  // namespace
}  // namespace skinspace
