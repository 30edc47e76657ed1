#include "table/skin_table.h"

#include <cmath>

namespace skinspace {

void SkinTable::spectrum(size_t node, float* out) const {
    size_t W = wavelengths();
    if (pca_components == 0) {
        const float* s = &full_spectra[node * W];
        for (size_t l = 0; l < W; ++l) out[l] = s[l];
        return;
    }
    const float* c = &coefficients[node * size_t(pca_components)];
    for (size_t l = 0; l < W; ++l) {
        double v = mean_ln_r[l];
        for (int k = 0; k < pca_components; ++k) v += double(c[k]) * basis[size_t(k) * W + l];
        out[l] = float(std::exp(v));
    }
}

}  // namespace skinspace
