#pragma once
// The 5-D parameter grid of a table: one axis per parameter, nodes uniformly spaced in a
// warped coordinate u = warp(value) (MODEL.md "table axis (warp)").
//
// Node order is row-major in the axis order melanin, eumelanin_ratio, blood, oxygenation,
// thickness_um (thickness fastest). The bake relies on this: the epidermal pair (melanin,
// eumelanin_ratio) and the dermal pair (blood, oxygenation) each form one contiguous index.
// Immutable value type; safe to share across threads.
#include <array>
#include <string>
#include <vector>

#include "physics/skin_params.h"  // kParamCount, kParamNames: the axis order

namespace skinspace {

enum class Warp { linear, sqrt, cbrt, quartic_root };

// "linear" | "sqrt" | "cbrt" | "quartic_root"; throws std::invalid_argument listing them.
Warp parse_warp(const std::string& name);
const char* warp_name(Warp w);
double warp_forward(Warp w, double value);  // value -> u
// u -> value, in double or float; inline, so that the RGB cache's vectorised batch lookup
// (float) and everything else (double) share one definition.
template <typename T>
inline T warp_inverse_t(Warp w, T u) {
    switch (w) {
        case Warp::linear: return u;
        case Warp::sqrt: return u * u;
        case Warp::cbrt: return u * u * u;
        case Warp::quartic_root: return (u * u) * (u * u);
    }
    return u;
}
inline double warp_inverse(Warp w, double u) { return warp_inverse_t(w, u); }
inline float warp_inverse_f(Warp w, float u) { return warp_inverse_t(w, u); }

struct Axis {
    std::string name;      // parameter name, e.g. "melanin"
    Warp warp = Warp::linear;
    double min = 0, max = 1;
    int nodes = 2;
    std::vector<double> values() const;  // node values (unwarped), min and max included
    double u_min() const { return warp_forward(warp, min); }
    double u_max() const { return warp_forward(warp, max); }
};

struct Grid {
    std::array<Axis, kParamCount> axes;
    size_t node_count() const;
    size_t epidermal_count() const { return size_t(axes[0].nodes) * axes[1].nodes; }
    size_t dermal_count() const { return size_t(axes[2].nodes) * axes[3].nodes; }
    size_t thickness_count() const { return size_t(axes[4].nodes); }
    // Flat node index from the epidermal index (melanin-major), dermal index and thickness index.
    size_t node(size_t epi, size_t derm, size_t k) const {
        return (epi * dermal_count() + derm) * thickness_count() + k;
    }
};

}  // namespace skinspace
