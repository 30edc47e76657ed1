#include "report/spectral_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "core/format.h"

namespace skinspace {

SpectralMetrics spectral_metrics(const std::vector<double>& m, const std::vector<double>& r,
                                 const std::vector<bool>& use) {
    if (m.size() != r.size() || m.size() != use.size())
        throw std::invalid_argument("spectral_metrics: sizes differ (measured " + std::to_string(m.size()) +
                                    ", model " + std::to_string(r.size()) + ", mask " +
                                    std::to_string(use.size()) + ")");
    double sq = 0, mm = 0, rr = 0, mr = 0;
    size_t n = 0;
    for (size_t i = 0; i < m.size(); ++i) {
        if (!use[i]) continue;
        const double d = m[i] - r[i];
        sq += d * d;
        mm += m[i] * m[i];
        rr += r[i] * r[i];
        mr += m[i] * r[i];
        ++n;
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    SpectralMetrics out;
    out.bands = n;
    if (n == 0) {
        out.rms = out.gfc = out.angle_deg = nan;
        return out;
    }
    out.rms = std::sqrt(sq / double(n));
    const double norm = std::sqrt(mm) * std::sqrt(rr);
    if (!(norm > 0)) {
        out.gfc = out.angle_deg = nan;
        return out;
    }
    const double cosine = std::clamp(mr / norm, -1.0, 1.0);  // rounding can leave |cos| 1e-16 above 1
    out.gfc = std::abs(cosine);
    out.angle_deg = std::acos(cosine) * 180.0 / M_PI;
    return out;
}

double special_metamerism_index(const Eigen::Vector3d& xyz1_ref, const Eigen::Vector3d& xyz2_ref,
                                const Eigen::Vector3d& xyz1_test, const Eigen::Vector3d& xyz2_test,
                                const Eigen::Vector3d& white_test) {
    Eigen::Vector3d corrected = xyz2_test;
    for (int c = 0; c < 3; ++c)
        if (xyz2_ref[c] > 0 && xyz1_ref[c] > 0) corrected[c] *= xyz1_ref[c] / xyz2_ref[c];
    return ciede2000(xyz_to_lab(xyz1_test, white_test), xyz_to_lab(corrected, white_test));
}

LinearResampler::LinearResampler(const std::vector<double>& from, const std::vector<double>& at) {
    if (from.size() < 2) throw std::invalid_argument("LinearResampler: the source grid needs >= 2 wavelengths");
    m_lo.reserve(at.size());
    m_t.reserve(at.size());
    for (double w : at) {
        if (!(w >= from.front() && w <= from.back()))
            throw std::invalid_argument("LinearResampler: " + format_number(w) + " nm is outside the grid " +
                                        format_number(from.front()) + "-" + format_number(from.back()) + " nm");
        size_t hi = size_t(std::upper_bound(from.begin(), from.end(), w) - from.begin());
        hi = std::clamp<size_t>(hi, 1, from.size() - 1);
        const size_t lo = hi - 1;
        m_lo.push_back(lo);
        m_t.push_back((w - from[lo]) / (from[hi] - from[lo]));
    }
}

std::vector<double> LinearResampler::apply(const std::vector<double>& from) const {
    std::vector<double> out(m_lo.size());
    apply(from.data(), out.data());
    return out;
}

double quantile(std::vector<double> v, double q) {
    v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
    if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(v.begin(), v.end());
    const double pos = std::clamp(q, 0.0, 1.0) * double(v.size() - 1);
    const size_t lo = size_t(std::floor(pos));
    const size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

}  // namespace skinspace
