#include "table/grid.h"

#include <cmath>
#include <stdexcept>

namespace skinspace {

Warp parse_warp(const std::string& n) {
    if (n == "linear") return Warp::linear;
    if (n == "sqrt") return Warp::sqrt;
    if (n == "cbrt") return Warp::cbrt;
    if (n == "quartic_root") return Warp::quartic_root;
    throw std::invalid_argument("unknown warp '" + n + "' (valid: linear, sqrt, cbrt, quartic_root)");
}

const char* warp_name(Warp w) {
    switch (w) {
        case Warp::linear: return "linear";
        case Warp::sqrt: return "sqrt";
        case Warp::cbrt: return "cbrt";
        case Warp::quartic_root: return "quartic_root";
    }
    return "?";
}

double warp_forward(Warp w, double v) {
    switch (w) {
        case Warp::linear: return v;
        case Warp::sqrt: return std::sqrt(v);
        case Warp::cbrt: return std::cbrt(v);
        case Warp::quartic_root: return std::sqrt(std::sqrt(v));
    }
    return v;
}

std::vector<double> Axis::values() const {
    std::vector<double> v(static_cast<size_t>(nodes));
    double a = u_min(), b = u_max();
    for (int i = 0; i < nodes; ++i) {
        double u = nodes == 1 ? a : a + (b - a) * double(i) / double(nodes - 1);
        v[size_t(i)] = warp_inverse(warp, u);
    }
    // Exact end points (the warp round trip may be off by an ulp).
    v.front() = min;
    if (nodes > 1) v.back() = max;
    return v;
}

size_t Grid::node_count() const {
    size_t n = 1;
    for (auto& a : axes) n *= size_t(a.nodes);
    return n;
}

}  // namespace skinspace
