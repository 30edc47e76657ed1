#pragma once
// A tabulated function y(x) with piecewise-linear interpolation, used for every spectrum read
// from config/data (extinction coefficients, CMFs, illuminants, water).
// Outside [x_front, x_back] it returns `outside` (the physics tables use 0 past their last
// sample, MODEL.md: "0 above 700 nm"); callers that must not extrapolate check `covers()`.
// Immutable after construction: safe for concurrent readers.
#include <vector>

namespace skinspace {

class Tabulated {
public:
    Tabulated() = default;
    // x strictly increasing, same size as y, size >= 2 (throws std::invalid_argument).
    Tabulated(std::vector<double> x, std::vector<double> y, double outside = 0.0);

    double operator()(double x) const;
    bool covers(double x) const { return !m_x.empty() && x >= m_x.front() && x <= m_x.back(); }
    const std::vector<double>& x() const { return m_x; }
    const std::vector<double>& y() const { return m_y; }

private:
    std::vector<double> m_x, m_y;
    double m_outside = 0.0;
};

}  // namespace skinspace
