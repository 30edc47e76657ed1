#include "core/tabulated.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace skinspace {

Tabulated::Tabulated(std::vector<double> x, std::vector<double> y, double outside)
    : m_x(std::move(x)), m_y(std::move(y)), m_outside(outside) {
    if (m_x.size() != m_y.size() || m_x.size() < 2)
        throw std::invalid_argument("Tabulated: need >= 2 samples and equal sizes (x " +
                                    std::to_string(m_x.size()) + ", y " +
                                    std::to_string(m_y.size()) + ")");
    for (size_t i = 1; i < m_x.size(); ++i)
        if (!(m_x[i] > m_x[i - 1]))
            throw std::invalid_argument("Tabulated: x must increase strictly, x[" +
                                        std::to_string(i) + "] = " + std::to_string(m_x[i]));
}

double Tabulated::operator()(double x) const {
    if (!covers(x)) return m_outside;
    auto it = std::upper_bound(m_x.begin(), m_x.end(), x);
    if (it == m_x.end()) return m_y.back();
    size_t i = size_t(it - m_x.begin());
    double x0 = m_x[i - 1], x1 = m_x[i];
    double f = (x - x0) / (x1 - x0);
    return m_y[i - 1] + f * (m_y[i] - m_y[i - 1]);
}

}  // namespace skinspace
