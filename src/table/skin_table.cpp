#include "table/skin_table.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace skinspace {

void SkinTable::require_spectra(const char* what) const {
    if (spectra_loaded) return;
    throw std::logic_error(std::string(what) +
                           ": this table was read without its spectra (TableReadOptions::load_spectra = false, "
                           "e.g. load_colour_table: colours only); read it with its spectra (read_table with the "
                           "default options, load_map_table) to ask for a spectrum");
}

void SkinTable::spectrum(size_t node, float* out) const {
    require_spectra("SkinTable::spectrum");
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
