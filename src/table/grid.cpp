#include "table/grid.h"

#include <cmath>
#include <stdexcept>

namespace skinspace {

Warp parse_warp(const std::string& n) {
    if (n == "linear") return Warp::Linear;
    if (n == "sqrt") return Warp::Sqrt;
    if (n == "cbrt") return Warp::Cbrt;
    if (n == "quartic_root") return Warp::QuarticRoot;
    throw std::invalid_argument("unknown warp '" + n + "' (valid: linear, sqrt, cbrt, quartic_root)");
}

const char* warp_name(Warp w) {
    switch (w) {
        case Warp::Linear: return "linear";
        case Warp::Sqrt: return "sqrt";
        case Warp::Cbrt: return "cbrt";
        case Warp::QuarticRoot: return "quartic_root";
    }
    return "?";
}

double warp_forward(Warp w, double v) {
    switch (w) {
        case Warp::Linear: return v;
        case Warp::Sqrt: return std::sqrt(v);
        case Warp::Cbrt: return std::cbrt(v);
        case Warp::QuarticRoot: return std::sqrt(std::sqrt(v));
    }
    return v;
}

double warp_inverse(Warp w, double u) {
    switch (w) {
        case Warp::Linear: return u;
        case Warp::Sqrt: return u * u;
        case Warp::Cbrt: return u * u * u;
        case Warp::QuarticRoot: return (u * u) * (u * u);
    }
    return u;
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
