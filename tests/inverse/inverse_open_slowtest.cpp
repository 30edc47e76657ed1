// Issue 4 acceptance of the FLANN inverse on the shipped table (lut/default.h5): closure,
// occlusion split and ramp smoothness, with the targets. Slow suite (ctest -L slow):
// it loads the 215,040-node table and inverts a few thousand colours.
//
// The occlusion and ramp targets are open (issue 4): where a figure misses its target the test
// fails and prints the figure. That is intended: do not loosen the targets to make it pass.
// Why they are open: tools/bench/occlusion_floor_tool measures the Bayes floor of the occlusion
// split on these very tones (0.058: no estimator from RGB alone reaches 0.05), and
// tools/bench/inverse_ramp_tool shows that even the posterior mean, a smooth function of the
// colour, varies in speed by more than 5x along this linear-RGB ramp.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "core/paths.h"
#include "inverse/inverse_map.h"
#include "inverse/typical_tones.h"
#include "table/table_io.h"

namespace skinspace {
namespace {

// Issue 4 targets.
constexpr double kClosureMedianDe00 = 0.05;
constexpr double kClosureP99De00 = 0.3;
constexpr double kOcclusionMedianAbsError = 0.05;
constexpr double kMelaninMedianRelError = 0.15;
constexpr double kRampMaxOverMedianStep = 5;

const InverseMap& inverse() {
    static const InverseMap inv(std::make_shared<const ForwardMap>(
        std::make_shared<const SkinTable>(read_table(default_table_path(), TableReadOptions{false}))));
    return inv;
}

double quantile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    double pos = q * double(v.size() - 1);
    size_t i = size_t(pos);
    return i + 1 < v.size() ? v[i] + (pos - double(i)) * (v[i + 1] - v[i]) : v[i];
}

TEST(InverseOpen, ClosureOnTypicalTones) {
    const InverseMap& inv = inverse();
    const ForwardMap& f = inv.forward();
    auto tones = typical_tones(f, 1000, 20240);
    std::vector<double> de;
    for (size_t i = 0; i < tones.size(); ++i) {
        ForwardColor c = f.color(tones[i]);
        InverseResult r = inv.invert(c.rgb_linear);
        ForwardColor back = f.color(r.params);
        EXPECT_FALSE(back.clamped) << "tone " << i;
        de.push_back(ciede2000(xyz_to_lab(r.occlusion * back.xyz, f.white_xyz()), c.lab));
    }
    double med = quantile(de, 0.5), p99 = quantile(de, 0.99);
    std::printf("closure dE00 (default table, 1000 tones): median %.4f p99 %.4f\n", med, p99);
    EXPECT_LE(med, kClosureMedianDe00);
    EXPECT_LE(p99, kClosureP99De00);
}

TEST(InverseOpen, OcclusionIsSplitFromMelanin) {
    const InverseMap& inv = inverse();
    const ForwardMap& f = inv.forward();
    auto tones = typical_tones(f, 1000, 20240);
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> O(0.3, 1.0);
    std::vector<double> oerr, merr;
    for (size_t i = 0; i < tones.size(); ++i) {
        double o = O(rng);
        InverseResult r = inv.invert(o * f.color(tones[i]).rgb_linear);
        EXPECT_FALSE(f.color(r.params).clamped) << "tone " << i;
        oerr.push_back(std::abs(r.occlusion - o));
        merr.push_back(std::abs(r.params.melanin - tones[i].melanin) / tones[i].melanin);
    }
    double mo = quantile(oerr, 0.5), mm = quantile(merr, 0.5);
    std::printf("occlusion o~U[0.3,1] (default table, 1000 tones): median |o_est - o| %.4f, median relative "
                "melanin error %.3f\n",
                mo, mm);
    EXPECT_LE(mo, kOcclusionMedianAbsError);
    EXPECT_LE(mm, kMelaninMedianRelError);
}

TEST(InverseOpen, RampGivesSmoothParameterCurves) {
    const InverseMap& inv = inverse();
    const ForwardMap& f = inv.forward();
    // The acceptance ramp (inverse/typical_tones.h): light to dark skin, linear sRGB.
    const SkinRamp ramp = acceptance_ramp();
    Eigen::Vector3d ca = f.color(ramp.light).rgb_linear, cb = f.color(ramp.dark).rgb_linear;
    constexpr int kSteps = 1000;
    std::vector<std::array<double, kFitDims>> curve;
    for (int i = 0; i <= kSteps; ++i) {
        InverseResult r = inv.invert(ca + (cb - ca) * (double(i) / kSteps));
        auto p = params_to_array(r.params);
        curve.push_back({p[0], p[1], p[2], p[3], p[4], r.occlusion});
    }
    const char* names[kFitDims] = {"melanin", "eumelanin_ratio", "blood", "oxygenation", "thickness_um", "occlusion"};
    for (int d = 0; d < kFitDims; ++d) {
        std::vector<double> st;
        for (int i = 0; i < kSteps; ++i) st.push_back(std::abs(curve[i + 1][d] - curve[i][d]));
        double med = quantile(st, 0.5), mx = quantile(st, 1);
        double ratio = mx == 0 ? 0 : (med > 0 ? mx / med : INFINITY);
        std::printf("ramp %s: max step %.3g, median step %.3g, ratio %.3g\n", names[d], mx, med, ratio);
        EXPECT_LE(ratio, kRampMaxOverMedianStep) << names[d];
    }
}

}  // namespace
}  // namespace skinspace
