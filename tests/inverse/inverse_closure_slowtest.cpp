// Issue 13 closure acceptance of the table inverse on the shipped table (lut/default.h5): the
// fit closes on colours the model makes over the full table ranges and off the typical box,
// at o = 1 and under occlusion, and keeps the occlusion / melanin split of the posterior start
// on the issue 4 acceptance tones. Slow suite (ctest -L slow): it loads the 215,040-node table.
// The figures with more tones: tools/bench/inverse_closure_tool (tone sets).
#include <gtest/gtest.h>

#include <algorithm>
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

// Issue 13 targets (dE00). The colours are the forward map's own, so an exact solution exists:
// the table's interpolation error (forward_accuracy_tool: ~0.1-0.3 dE00 against fresh Monte
// Carlo) does not enter, and these targets sit well below it, i.e. the fit loses nothing
// the table could resolve.
constexpr double kClosureMedianDe00 = 0.01;
constexpr double kClosureP99De00 = 0.05;
// Regression guards on the issue 4 acceptance tones (typical box, o ~ U[0.3, 1], 1000 tones),
// inverted with the prior they are drawn from (--prior typical). On the paper's table the
// inverse gave median relative melanin error 0.127 and median |o error| 0.068 on these very
// tones, the Bayes floor of any RGB-only estimator being 0.108 / 0.059. The shipped table is
// the calibrated model since issue 14, where melanin and occlusion are harder to tell apart:
// the floor itself is 0.120 / 0.072 and the inverse gives 0.146 / 0.0795
// (`occlusion_floor_tool lut/default.h5 --prior typical`, same tones and seeds). Guards: those
// + ~5 % for the sampling noise of a 1000-tone median.
constexpr double kMelaninMedianRelError = 0.154;
constexpr double kOcclusionMedianAbsError = 0.084;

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

void expect_closure(const ToneBox& box, const char* name) {
    const InverseMap& inv = inverse();
    const ForwardMap& f = inv.forward();
    auto tones = box_tones(f, 1000, 5150, box);
    std::mt19937_64 rng(5151);
    std::uniform_real_distribution<double> O(0.3, 1.0);
    for (int occluded = 0; occluded < 2; ++occluded) {
        std::vector<double> de;
        for (const SkinParams& p : tones) {
            const double o = occluded ? O(rng) : 1.0;
            const ForwardColor c = f.color(p);
            const InverseResult r = inv.invert(o * c.rgb_linear);
            const ForwardColor back = f.color(r.params);
            EXPECT_FALSE(back.clamped);
            de.push_back(ciede2000(xyz_to_lab(r.occlusion * back.xyz, f.white_xyz()), xyz_to_lab(o * c.xyz, f.white_xyz())));
        }
        const double med = quantile(de, 0.5), p99 = quantile(de, 0.99);
        std::printf("closure %s, %s: median %.4f p99 %.4f max %.4f\n", name, occluded ? "o ~ U[0.3, 1]" : "o = 1", med,
                    p99, quantile(de, 1));
        EXPECT_LE(med, kClosureMedianDe00) << name << (occluded ? ", occluded" : "");
        EXPECT_LE(p99, kClosureP99De00) << name << (occluded ? ", occluded" : "");
    }
}

TEST(InverseClosure, FullTableRanges) { expect_closure(full_range_box(), "full table ranges"); }

TEST(InverseClosure, OffTypicalTones) { expect_closure(off_typical_box(), "off-typical"); }

TEST(InverseClosure, KeepsTheOcclusionAndMelaninSplitOnTypicalTones) {
    InverseOptions typical;
    typical.prior_source = PriorSource::typical;
    const InverseMap inv(inverse().forward_ptr(), typical);
    const ForwardMap& f = inv.forward();
    auto tones = typical_tones(f, 1000, 20240);
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> O(0.3, 1.0);
    std::vector<double> oerr, merr;
    for (const SkinParams& p : tones) {
        const double o = O(rng);
        const InverseResult r = inv.invert(o * f.color(p).rgb_linear);
        oerr.push_back(std::abs(r.occlusion - o));
        merr.push_back(std::abs(r.params.melanin - p.melanin) / p.melanin);
    }
    const double mo = quantile(oerr, 0.5), mm = quantile(merr, 0.5);
    std::printf("typical tones o ~ U[0.3, 1]: median |o error| %.4f, median relative melanin error %.3f\n", mo, mm);
    EXPECT_LE(mo, kOcclusionMedianAbsError);
    EXPECT_LE(mm, kMelaninMedianRelError);
}

}  // namespace
}  // namespace skinspace
