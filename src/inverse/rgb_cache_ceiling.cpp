// RgbCache::column_ceilings_w: the gamut's top per chromaticity column, from the stored fits.
#include <cmath>
#include <limits>

#include "inverse/rgb_cache.h"

namespace skinspace {

std::vector<float> RgbCache::column_ceilings_w(double in_gamut_de00) const {
    const size_t n = size_t(m_n);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<float> ceiling(n * n, nan);
    const float threshold = float(in_gamut_de00);
    for (size_t col = 0; col < n * n; ++col) {
        // Down from the top of the column: the first solved point inside the gamut. Occlusion
        // only darkens, so everything below it (at this chromaticity) is inside as well.
        for (size_t iw = n; iw-- > 0;) {
            const size_t p = iw * n * n + col;
            if (!(m_x[p * Slot::stride + Slot::valid] > 0)) continue;
            const float r = m_aux[p * AuxSlot::stride + AuxSlot::residual];
            if (!(r < threshold)) continue;
            double w = m_min[0] + double(iw) * m_step[0];
            // The point above, when solved and outside: the residual grows about linearly with
            // the distance above the gamut, so the crossing is interpolated between the two.
            if (iw + 1 < n) {
                const size_t q = p + n * n;
                const float ra = m_aux[q * AuxSlot::stride + AuxSlot::residual];
                if (m_x[q * Slot::stride + Slot::valid] > 0 && std::isfinite(ra) && ra > r)
                    w += m_step[0] * double((threshold - r) / (ra - r));
            }
            ceiling[col] = float(w);
            break;
        }
    }
    return ceiling;
}

}  // namespace skinspace
