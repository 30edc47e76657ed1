#pragma once
// Exposure: one global gain k applied to the working-space (linear Rec.709) colours before the
// inverse, because a captured albedo is calibrated to reflectance only up to a scale
// (`skinspace invert --exposure auto|K`, issue 13).
//
// Why a gain can be estimated at all. rgb = o * albedo(p) with o <= 1: occlusion only darkens,
// so at each chromaticity the model makes colours up to a ceiling of brightness (the brightest
// skin of that hue) and everything below it. A gain moves a colour's brightness, never its
// chromaticity. A pixel above its ceiling is evidence that the image is brighter than
// reflectance; a pixel below it says nothing (occlusion or melanin explain any darkening).
//
// The rule of `auto` (estimate_exposure): the largest gain k <= 1 that puts kAutoInGamutShare
// (99.5 %) of the skin pixels whose chromaticity the model can make inside the gamut, i.e.
//   k = min(1, quantile_{1 - share}(k_max_i)),  k_max_i = ceiling(chroma_i) / brightness_i,
// over the masked pixels (every pixel without a mask). It is the smallest correction that
// makes the image consistent with the model: an image already inside keeps k = 1, and k never
// brightens (the gamut cannot tell under-exposure from occlusion). 0.5 % is left for
// specular or mislabelled pixels, which should not darken the whole face.
// The gain is undefined (nullopt) when no pixel is reachable (a chromaticity the model does not
// make, or only at a gain below kMinAutoGain: an all-black, all-white or non-skin image);
// callers then use 1 and say so.
//
// GamutCeiling is read from an RgbCache's solved lattice (column_ceilings_w): in the cache's
// log axes (w = mean ln rgb, c1 = ln r - ln g, c2 = ln g - ln b) the ceiling is a surface
// w_top(c1, c2), bilinear between lattice columns. Its resolution is the cache's (64: ~5 %
// in brightness between points, the crossing interpolated from the fits' residuals).
//
// Thread-safety: GamutCeiling is immutable after construction; max_gain is const and safe
// from any number of threads. ExposureHistogram is not thread-safe (one per thread, merged).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "inverse/inverter.h"
#include "inverse/rgb_cache.h"

namespace skinspace {

constexpr double kAutoInGamutShare = 0.995;  // share of reachable skin put inside by `auto`
// A pixel that only a gain below this fits is counted unreachable: no capture is 10x brighter
// than reflectance, and near black CIEDE2000 is blind enough that almost any hue "fits" (an
// all-white image would otherwise get a gain of ~0.001).
constexpr double kMinAutoGain = 0.1;

// --exposure: "auto" or a positive finite gain. Throws std::invalid_argument naming the value,
// the valid range and what to do (0, negative, NaN, Inf, text).
struct ExposureChoice {
    bool automatic = false;
    double gain = 1.0;  // when not automatic
};
ExposureChoice parse_exposure(const std::string& text);

class GamutCeiling {
public:
    // From the cache's solved lattice; in_gamut_de00 as the inverse's in-gamut rule.
    GamutCeiling(const RgbCache& cache, double in_gamut_de00);
    // The largest gain that keeps the linear Rec.709 colour inside the gamut (k_max above; may
    // be > 1), or NaN when no gain does (chromaticity outside the model's, a channel <= 0 or
    // non-finite).
    float max_gain(const float rgb[3]) const;
    // ln of max_gain, NaN where that is NaN. The histogram's input: a texture's 20 M pixels
    // need no exp here and log there (0.3 s of 2 cores).
    double max_log_gain(const float rgb[3]) const;

private:
    int m_n = 0;
    double m_min[3] = {0, 0, 0}, m_step[3] = {1, 1, 1};
    std::vector<float> m_top;  // column ceilings (w), NaN where none
};

// Histogram of ln k_max (bins of 0.001, i.e. 0.1 % in gain, over gains e^-12 .. e^12) plus the
// count of pixels no gain puts inside.
class ExposureHistogram {
public:
    void add(float max_gain);  // NaN = unreachable
    void merge(const ExposureHistogram& other);
    uint64_t reachable() const { return m_reachable; }
    uint64_t unreachable() const { return m_unreachable; }
    // Share of the reachable pixels inside the gamut at gain k.
    double share_inside(double gain) const;
    // The rule above; nullopt when no pixel is reachable.
    std::optional<double> auto_gain(double share = kAutoInGamutShare) const;

    static constexpr double kBin = 0.001, kLnMax = 12.0;
    static constexpr int kBins = int(2 * kLnMax / kBin) + 1;
    // The bin of a reachable ln k_max; -1 when unreachable (NaN or below kMinAutoGain).
    static int bin_of_log(double ln_max_gain);
    // Adds counts[b] pixels to bin b (kBins entries) and `unreachable` to the unreachable count.
    void add_counts(const uint64_t* counts, uint64_t unreachable);

private:
    std::vector<uint64_t> m_count = std::vector<uint64_t>(kBins, 0);
    uint64_t m_reachable = 0, m_unreachable = 0;
};

// The ceiling an inverter's colours are judged against: from its own cache (method cache), else
// the table's usable cache file (cache_store.h), else, with `build`, the full cache built and
// saved as method cache would (minutes for a new table). nullptr when there is none and !build.
// The inverse options' in_gamut_de00 is the in-gamut rule.
std::unique_ptr<GamutCeiling> gamut_ceiling_for(const Inverter& inverter, bool build);

// Adds every colour (n x 3 linear Rec.709, row-major) to the histogram (OpenMP inside); with
// `mask` (n weights) only the colours whose weight is > 0.5 (the texture mask's rule).
void add_to_exposure_histogram(const GamutCeiling& ceiling, const float* rgb, size_t n, ExposureHistogram& hist,
                               const float* mask = nullptr);

// Multiplies n x 3 colours by gain (no-op for gain 1).
void apply_exposure(float* rgb, size_t n, double gain);

// One line for stderr when much of the skin is outside the gamut without --exposure auto
// (empty when it is not: share inside at gain 1 >= kWarnInsideShare).
constexpr double kWarnInsideShare = 0.95;
std::string exposure_warning(const ExposureHistogram& hist);

}  // namespace skinspace
