// inverse_ramp_tool: smoothness of the inverse along 1000-step ramps between two skin colours
// (issue 4: no step larger than 5x the median step), for the fitted inverse and for its
// posterior-mean start alone (a smooth function of the colour by construction).
//
// usage: inverse_ramp_tool [TABLE=lut/default.h5]
//
// Endpoints: acceptance_ramp() (inverse/typical_tones.h, as the slow tests), light skin (melanin 0.02, blood
// 0.01, 80 um) to dark skin (0.25, 0.08, 180 um), the rest at the defaults, o = 1. Ramps:
//   linear  - linear in linear sRGB (as the slow test),
//   lab     - linear in CIELAB,
//   srgb    - linear in sRGB-encoded values,
//   skin    - the colours of the parameters interpolated linearly in the warped axes (the ramp
//             along the skin manifold, whose true parameters move at constant speed).
// Prints, per ramp and parameter, max step / median step.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "color/cielab.h"
#include "color/srgb.h"
#include "core/paths.h"
#include "inverse/inverse_map.h"
#include "inverse/typical_tones.h"
#include "table/table_io.h"

using namespace skinspace;

namespace {

using Curve = std::vector<std::array<double, kFitDims>>;

void print_ratios(const char* ramp, const char* who, const Curve& c) {
    std::printf("  %-7s %-10s", ramp, who);
    for (int d = 0; d < kFitDims; ++d) {
        std::vector<double> st;
        for (size_t i = 0; i + 1 < c.size(); ++i) st.push_back(std::abs(c[i + 1][size_t(d)] - c[i][size_t(d)]));
        double mx = *std::max_element(st.begin(), st.end());
        std::nth_element(st.begin(), st.begin() + long(st.size() / 2), st.end());
        double med = st[st.size() / 2];
        std::printf(" %9.3g", mx == 0 ? 0.0 : (med > 0 ? mx / med : INFINITY));
    }
    std::printf("\n");
}

}  // namespace

int main(int argc, char** argv) {
    const std::string table = argc > 1 ? argv[1] : default_table_path();
    auto f = std::make_shared<const ForwardMap>(
        std::make_shared<const SkinTable>(read_table(table, TableReadOptions{false})));
    const InverseMap inv(f);
    const PosteriorStart post(*f, inv.options().prior, inv.options().posterior);
    const SkinRamp ramp = acceptance_ramp();
    const ForwardColor ca = f->color(ramp.light), cb = f->color(ramp.dark);
    const WarpedParams ua = f->to_warped(ramp.light), ub = f->to_warped(ramp.dark);
    constexpr int kSteps = 1000;
    std::printf("table %s; max step / median step over %d steps (target <= 5)\n", table.c_str(), kSteps);
    std::printf("  %-7s %-10s %9s %9s %9s %9s %9s %9s\n", "ramp", "estimate", "melanin", "eumel", "blood", "oxygen",
                "thickness", "occlusion");
    const char* names[4] = {"linear", "lab", "srgb", "skin"};
    for (int mode = 0; mode < 4; ++mode) {
        Curve fit, start;
        size_t misses = 0;
        for (int i = 0; i <= kSteps; ++i) {
            const double t = double(i) / kSteps;
            Eigen::Vector3d rgb;
            if (mode == 0) {
                rgb = ca.rgb_linear + (cb.rgb_linear - ca.rgb_linear) * t;
            } else if (mode == 1) {
                rgb = xyz_to_linear_srgb(lab_to_xyz(ca.lab + (cb.lab - ca.lab) * t, f->white_xyz()));
            } else if (mode == 2) {
                for (int c = 0; c < 3; ++c) {
                    double ea = srgb_encode(ca.rgb_linear[c]), eb = srgb_encode(cb.rgb_linear[c]);
                    rgb[c] = srgb_decode(ea + (eb - ea) * t);
                }
            } else {
                WarpedParams u;
                for (int d = 0; d < kParamCount; ++d) u[size_t(d)] = ua[size_t(d)] + (ub[size_t(d)] - ua[size_t(d)]) * t;
                rgb = f->color(f->from_warped(u)).rgb_linear;
            }
            const InverseResult r = inv.invert(rgb);
            auto p = params_to_array(r.params);
            fit.push_back({p[0], p[1], p[2], p[3], p[4], r.occlusion});
            FitVector x = FitVector::Zero();
            if (!post.estimate(rgb, x)) ++misses;
            WarpedParams u;
            for (int d = 0; d < kParamCount; ++d) u[size_t(d)] = x[d];
            auto q = params_to_array(f->from_warped(u));
            start.push_back({q[0], q[1], q[2], q[3], q[4], std::exp(x[kParamCount])});
        }
        print_ratios(names[mode], "fit", fit);
        print_ratios(names[mode], "posterior", start);
        if (misses) std::printf("  (%zu colours of this ramp have no posterior estimate)\n", misses);
    }
    return 0;
}
