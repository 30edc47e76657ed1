#include "report/measured_baseline.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "color/color_matcher.h"
#include "report/spectral_metrics.h"

namespace skinspace {

double band_ratio(const std::vector<double>& wavelength_nm, const std::vector<double>& measured,
                  const std::vector<double>& model, const std::vector<bool>& use, double lo_nm, double hi_nm) {
    const size_t n = wavelength_nm.size();
    if (measured.size() != n || model.size() != n || use.size() != n)
        throw std::invalid_argument("band_ratio: measured, model and mask need one value per wavelength (" +
                                    std::to_string(n) + ")");
    std::vector<double> r;
    for (size_t i = 0; i < n; ++i)
        if (use[i] && wavelength_nm[i] >= lo_nm && wavelength_nm[i] <= hi_nm && measured[i] > 0 &&
            std::isfinite(model[i]))
            r.push_back(model[i] / measured[i]);
    return quantile(r, 0.5);
}

MeanSpectrum mean_measured_spectrum(const std::vector<const MeasuredSpectra*>& sets,
                                    const std::vector<std::string>& labels, const std::vector<double>& grid_nm,
                                    const std::vector<std::pair<size_t, size_t>>& exclude) {
    if (grid_nm.empty()) throw std::invalid_argument("mean_measured_spectrum: empty wavelength grid");
    const size_t G = grid_nm.size();
    std::vector<double> sum(G, 0.0), count(G, 0.0);
    MeanSpectrum out;
    out.wavelength_nm = grid_nm;
    out.sources = labels;
    for (size_t k = 0; k < sets.size(); ++k) {
        const MeasuredSpectra& m = *sets[k];
        for (size_t s = 0; s < m.size(); ++s) {
            if (std::find(exclude.begin(), exclude.end(), std::make_pair(k, s)) != exclude.end()) continue;
            // The spectrum's measured range: first to last measured band.
            size_t first = m.wavelength_nm.size(), last = 0;
            for (size_t i = 0; i < m.wavelength_nm.size(); ++i)
                if (m.measured[s][i]) {
                    first = std::min(first, i);
                    last = i;
                }
            if (first > last) continue;
            ++out.spectra;
            for (size_t g = 0; g < G; ++g) {
                const double w = grid_nm[g];
                if (w < m.wavelength_nm[first] || w > m.wavelength_nm[last]) continue;
                const auto it = std::lower_bound(m.wavelength_nm.begin() + long(first),
                                                 m.wavelength_nm.begin() + long(last) + 1, w);
                const size_t hi = size_t(it - m.wavelength_nm.begin());
                double v;
                if (m.wavelength_nm[hi] == w || hi == first) v = m.values[s][hi];
                else {
                    const size_t lo = hi - 1;
                    const double t = (w - m.wavelength_nm[lo]) / (m.wavelength_nm[hi] - m.wavelength_nm[lo]);
                    v = (1 - t) * m.values[s][lo] + t * m.values[s][hi];
                }
                sum[g] += v;
                count[g] += 1;
            }
        }
    }
    if (out.spectra == 0) throw std::invalid_argument("mean_measured_spectrum: no measured spectrum to average");
    out.reflectance.assign(G, NAN);
    for (size_t g = 0; g < G; ++g)
        if (count[g] > 0) out.reflectance[g] = sum[g] / count[g];
    // Hold the nearest covered value where nothing covered the grid point.
    for (size_t g = 0; g < G; ++g) {
        if (count[g] > 0) continue;
        out.held_nm.push_back(grid_nm[g]);
        double best = INFINITY;
        for (size_t h = 0; h < G; ++h)
            if (count[h] > 0 && std::abs(grid_nm[h] - grid_nm[g]) < best) {
                best = std::abs(grid_nm[h] - grid_nm[g]);
                out.reflectance[g] = sum[h] / count[h];
            }
    }
    return out;
}

double mean_spectrum_y_d65(const MeanSpectrum& mean) {
    const ColorMatcher d65(mean.wavelength_nm, "D65", "2");
    return d65.xyz(mean.reflectance)(1);
}

}  // namespace skinspace
