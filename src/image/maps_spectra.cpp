#include "image/maps_spectra.h"

#include <cmath>
#include <stdexcept>

#include "image/exr_layers.h"
#include "image/map_layers.h"

namespace skinspace {

MeasuredSpectra spectra_from_maps(const ForwardMap& forward, const std::string& maps_path, size_t max_samples) {
    LayeredExrReader in(maps_path);
    require_maps_layers(in);
    const int w = in.width(), h = in.height();
    const size_t pixels = size_t(w) * size_t(h);
    const int step = std::max(1, int(std::ceil(std::sqrt(double(pixels) / double(std::max<size_t>(1, max_samples))))));
    std::vector<std::string> names(kParamLayers.begin(), kParamLayers.end());
    const bool has_o = in.has_channel(kOcclusionLayer), has_gamut = in.has_channel(kInGamutLayer),
               has_mask = in.has_channel(kMaskLayer);
    if (has_o) names.push_back(kOcclusionLayer);
    if (has_gamut) names.push_back(kInGamutLayer);
    if (has_mask) names.push_back(kMaskLayer);
    std::vector<std::vector<float>> row(names.size(), std::vector<float>(size_t(w)));
    std::vector<float*> ptr;
    for (auto& r : row) ptr.push_back(r.data());
    MeasuredSpectra out;
    out.path = maps_path;
    out.wavelength_nm = forward.table().wavelengths_nm;
    std::vector<SkinParams> params;
    std::vector<float> occ;
    for (int y = step / 2; y < h; y += step) {
        in.read_rows(y, 1, names, ptr);
        for (int x = step / 2; x < w; x += step) {
            size_t k = kParamCount + (has_o ? 1 : 0);
            if (has_gamut && !(row[k++][size_t(x)] > 0.5f)) continue;
            if (has_mask && !(row[k][size_t(x)] > 0.5f)) continue;
            params.push_back({row[0][size_t(x)], row[1][size_t(x)], row[2][size_t(x)], row[3][size_t(x)], row[4][size_t(x)]});
            occ.push_back(has_o ? row[kParamCount][size_t(x)] : 1.0f);
            out.names.push_back("x" + std::to_string(x) + "_y" + std::to_string(y));
        }
    }
    if (params.empty())
        throw std::runtime_error("'" + maps_path + "' has no pixel the inversion explained (fit.in_gamut is 0 everywhere)");
    const size_t W = out.wavelength_nm.size();
    std::vector<float> spectra(params.size() * W);
    forward.spectra(params.data(), params.size(), spectra.data());
    for (size_t s = 0; s < params.size(); ++s) {
        std::vector<double> v(W);
        for (size_t i = 0; i < W; ++i) v[i] = double(occ[s]) * double(spectra[s * W + i]);
        out.values.push_back(std::move(v));
        out.measured.emplace_back(W, true);
    }
    out.notes.push_back(maps_path + ": " + std::to_string(params.size()) + " spectra from the maps (every " +
                        std::to_string(step) + "th pixel each way, in gamut)");
    return out;
}

}  // namespace skinspace
