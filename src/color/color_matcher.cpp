#include "color/color_matcher.h"
#include "core/format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace skinspace {
namespace {

void check_grid(const std::vector<double>& g) {
    if (g.empty()) throw std::invalid_argument("ColorMatcher: empty wavelength grid");
    for (size_t i = 0; i < g.size(); ++i) {
        if (!std::isfinite(g[i]))
            throw std::invalid_argument("ColorMatcher: wavelength " + std::to_string(i) +
                                        " is not finite");
        if (i > 0 && !(g[i] > g[i - 1]))
            throw std::invalid_argument("ColorMatcher: wavelengths must increase strictly; " +
                                        format_number(g[i]) + " nm follows " + format_number(g[i - 1]) + " nm");
    }
    const bool any_inside = std::any_of(g.begin(), g.end(), [](double nm) {
        return nm >= kColorMinNm && nm <= kColorMaxNm;
    });
    if (!any_inside)
        throw std::invalid_argument("ColorMatcher: the grid " + format_number(g.front()) + "-" +
                                    format_number(g.back()) + " nm has no sample inside " +
                                    format_number(kColorMinNm) + "-" + format_number(kColorMaxNm) +
                                    " nm; colour needs at least one");
}

}  // namespace

ColorMatcher::ColorMatcher(std::vector<double> wavelength_nm, const std::string& illuminant,
                           const std::string& observer, IntegrationRule rule)
    : ColorMatcher(std::move(wavelength_nm), load_illuminant(illuminant), load_observer(observer),
                   rule) {}

ColorMatcher::ColorMatcher(std::vector<double> wavelength_nm, const Illuminant& illuminant,
                           const Observer& observer, IntegrationRule rule)
    : m_wavelength_nm(std::move(wavelength_nm)),
      m_illuminant_name(illuminant.name),
      m_observer_key(observer.key),
      m_rule(rule) {
    check_grid(m_wavelength_nm);
    const std::vector<double>& g = m_wavelength_nm;
    const size_t n = g.size();
    m_weights = Eigen::MatrixX3d::Zero(Eigen::Index(n), 3);

    // Integer node indices avoid accumulating 380 + k*step rounding; the 5 nm nodes coincide
    // with the illuminant's table rows, so S is read there without interpolation.
    const int step_nm = rule == IntegrationRule::cie_5nm ? 5 : 1;
    const int first = int(kColorMinNm), last = int(kColorMaxNm);
    for (int node = first; node <= last; node += step_nm) {
        const double nm = node;
        const Eigen::Vector3d w = illuminant.at(nm) * observer.at(nm);
        // Distribute the node's weight onto the samples that linearly interpolate R(nm); this
        // makes W^T R equal to the sum over nodes of the interpolated reflectance.
        if (nm <= g.front()) {
            m_weights.row(0) += w.transpose();
        } else if (nm >= g.back()) {
            m_weights.row(Eigen::Index(n - 1)) += w.transpose();
        } else {
            const size_t hi = size_t(std::upper_bound(g.begin(), g.end(), nm) - g.begin());
            const size_t lo = hi - 1;
            const double t = (nm - g[lo]) / (g[hi] - g[lo]);
            m_weights.row(Eigen::Index(lo)) += (1.0 - t) * w.transpose();
            m_weights.row(Eigen::Index(hi)) += t * w.transpose();
        }
    }
    const double y_sum = m_weights.col(1).sum();
    if (!(y_sum > 0.0))
        throw std::invalid_argument("ColorMatcher: illuminant '" + illuminant.name +
                                    "' has no power in 380-780 nm; cannot normalise Y");
    m_weights /= y_sum;
    m_weights_f = m_weights.cast<float>();
    m_white_xyz = m_weights.colwise().sum().transpose();

    std::string note;
    if (g.front() > kColorMinNm)
        note = format_number(kColorMinNm) + "-" + format_number(g.front()) + " nm held at the " +
               format_number(g.front()) + " nm value";
    if (g.back() < kColorMaxNm)
        note += (note.empty() ? "" : "; ") + format_number(g.back()) + "-" + format_number(kColorMaxNm) +
                " nm held at the " + format_number(g.back()) + " nm value";
    m_extrapolation_note = note;
}

Eigen::Vector3d ColorMatcher::xyz(const double* reflectance, size_t n) const {
    if (n != m_wavelength_nm.size())
        throw std::invalid_argument("ColorMatcher::xyz: spectrum has " + std::to_string(n) +
                                    " values, the grid has " +
                                    std::to_string(m_wavelength_nm.size()));
    Eigen::Map<const Eigen::VectorXd> r(reflectance, Eigen::Index(n));
    return m_weights.transpose() * r;
}

Eigen::Vector3d ColorMatcher::xyz(const std::vector<double>& reflectance) const {
    return xyz(reflectance.data(), reflectance.size());
}

Eigen::MatrixX3d ColorMatcher::xyz(const Eigen::Ref<const Eigen::MatrixXd>& spectra_rows) const {
    if (size_t(spectra_rows.cols()) != m_wavelength_nm.size())
        throw std::invalid_argument("ColorMatcher::xyz: spectra have " +
                                    std::to_string(spectra_rows.cols()) +
                                    " columns, the grid has " +
                                    std::to_string(m_wavelength_nm.size()));
    return spectra_rows * m_weights;
}

Eigen::MatrixX3f ColorMatcher::xyz(const Eigen::Ref<const Eigen::MatrixXf>& spectra_rows) const {
    if (size_t(spectra_rows.cols()) != m_wavelength_nm.size())
        throw std::invalid_argument("ColorMatcher::xyz: spectra have " +
                                    std::to_string(spectra_rows.cols()) +
                                    " columns, the grid has " +
                                    std::to_string(m_wavelength_nm.size()));
    return spectra_rows * m_weights_f;
}

}  // namespace skinspace
