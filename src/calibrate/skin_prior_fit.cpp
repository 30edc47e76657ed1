#include "calibrate/skin_prior_fit.h"

#include <algorithm>
#include <stdexcept>

#include "report/spectral_metrics.h"
#include "physics/skin_params.h"

namespace skinspace {

SkinPrior skin_prior_from_fits(const std::vector<SpectrumParams>& params, const ModelConfig& m,
                               const std::string& source) {
    if (params.empty()) throw std::invalid_argument("skin_prior_from_fits: no fitted spectra");
    const ParameterRange ranges[5] = {m.melanin, m.eumelanin_ratio, m.blood, m.oxygenation, m.thickness_um};
    SkinPrior p;
    p.source = source;
    auto column = [&](int q) {
        std::vector<double> v;
        for (const SpectrumParams& s : params) v.push_back(s[size_t(q)]);
        return v;
    };
    for (int d = 0; d < 5; ++d) {
        const ParameterRange r = ranges[d];
        const std::vector<double> v = column(d);
        double lo = quantile(v, 0.05), hi = quantile(v, 0.95), c = quantile(v, 0.5);
        if (d == 0) lo = kTypicalSkinMin[0], hi = kTypicalSkinMax[0];
        const double min_span = 0.02 * (r.max - r.min);
        if (hi - lo < min_span) {
            const double mid = std::clamp(0.5 * (lo + hi), r.min + 0.5 * min_span, r.max - 0.5 * min_span);
            lo = mid - 0.5 * min_span, hi = mid + 0.5 * min_span;
        }
        lo = std::clamp(lo, r.min, r.max), hi = std::clamp(hi, r.min, r.max);
        p.min[size_t(d)] = lo, p.max[size_t(d)] = hi, p.center[size_t(d)] = std::clamp(c, lo, hi);
    }
    const std::vector<double> o = column(5);
    p.occlusion_min = std::clamp(quantile(o, 0.05), 1e-3, 0.99);
    p.occlusion_center = std::clamp(quantile(o, 0.5), p.occlusion_min, 1.0);
    const double at_one = double(std::count_if(o.begin(), o.end(), [](double x) { return x >= 0.995; }));
    p.unoccluded_fraction = std::min(at_one / double(o.size()), 0.99);
    return p;
}

}  // namespace skinspace
