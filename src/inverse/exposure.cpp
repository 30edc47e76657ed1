#include "inverse/exposure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "core/paths.h"
#include "inverse/cache_store.h"

namespace skinspace {

ExposureChoice parse_exposure(const std::string& text) {
    ExposureChoice c;
    if (text == "auto") {
        c.automatic = true;
        return c;
    }
    const std::string what = "--exposure '" + text + "'";
    const std::string range =
        ": give 'auto' (a gain estimated from the skin) or a gain > 0, e.g. 0.8 to darken the input by 20 %";
    size_t used = 0;
    double k = 0;
    try {
        k = std::stod(text, &used);
    } catch (const std::exception&) {
        throw std::invalid_argument(what + " is not a number" + range);
    }
    if (used != text.size()) throw std::invalid_argument(what + " is not a number" + range);
    if (!std::isfinite(k) || !(k > 0)) throw std::invalid_argument(what + " is outside (0, inf)" + range);
    if (k > 1e6) throw std::invalid_argument(what + " is above 1e6, surely not an exposure" + range);
    c.gain = k;
    return c;
}

GamutCeiling::GamutCeiling(const RgbCache& cache, double in_gamut_de00)
    : m_n(cache.resolution()), m_top(cache.column_ceilings_w(in_gamut_de00)) {
    for (int k = 0; k < 3; ++k) {
        m_min[k] = cache.lattice_min(k);
        m_step[k] = cache.lattice_step(k);
    }
}

float GamutCeiling::max_gain(const float rgb[3]) const { return float(std::exp(max_log_gain(rgb))); }

double GamutCeiling::max_log_gain(const float rgb[3]) const {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const float r = rgb[0], g = rgb[1], b = rgb[2];
    if (!(r > 0 && g > 0 && b > 0) || !(r < 1e30f && g < 1e30f && b < 1e30f)) return nan;
    const double lr = std::log(double(r)), lg = std::log(double(g)), lb = std::log(double(b));
    const double w = (lr + lg + lb) / 3.0;
    const double t1 = (lr - lg - m_min[1]) / m_step[1], t2 = (lg - lb - m_min[2]) / m_step[2];
    const double top = double(m_n - 1);
    if (!(t1 >= 0 && t1 <= top && t2 >= 0 && t2 <= top)) return nan;
    const int i1 = std::min(int(t1), m_n - 2), i2 = std::min(int(t2), m_n - 2);
    const double f1 = t1 - i1, f2 = t2 - i2;
    // Bilinear over the columns that have a ceiling (renormalised at the gamut's chromatic edge).
    double acc = 0, weight = 0;
    for (int c = 0; c < 4; ++c) {
        const int j1 = i1 + (c >> 1), j2 = i2 + (c & 1);
        const float v = m_top[size_t(j1) * size_t(m_n) + size_t(j2)];
        if (!std::isfinite(v)) continue;
        const double wc = ((c >> 1) ? f1 : 1 - f1) * ((c & 1) ? f2 : 1 - f2);
        acc += wc * v;
        weight += wc;
    }
    // A pixel whose cell is mostly outside the model's chromaticities is unreachable.
    if (!(weight > 0.5)) return nan;
    return acc / weight - w;
}

int ExposureHistogram::bin_of_log(double ln_max_gain) {
    static const double ln_min = std::log(kMinAutoGain);
    if (!std::isfinite(ln_max_gain) || !(ln_max_gain >= ln_min)) return -1;
    const double t = (ln_max_gain + kLnMax) / kBin;
    return int(std::clamp(t, 0.0, double(kBins - 1)));
}

void ExposureHistogram::add(float max_gain) {
    const int b = bin_of_log(max_gain > 0 ? std::log(double(max_gain)) : std::numeric_limits<double>::quiet_NaN());
    if (b < 0) {
        ++m_unreachable;
        return;
    }
    ++m_count[size_t(b)];
    ++m_reachable;
}

void ExposureHistogram::add_counts(const uint64_t* counts, uint64_t unreachable) {
    for (int b = 0; b < kBins; ++b) {
        m_count[size_t(b)] += counts[b];
        m_reachable += counts[b];
    }
    m_unreachable += unreachable;
}

void ExposureHistogram::merge(const ExposureHistogram& other) {
    for (size_t b = 0; b < m_count.size(); ++b) m_count[b] += other.m_count[b];
    m_reachable += other.m_reachable;
    m_unreachable += other.m_unreachable;
}

double ExposureHistogram::share_inside(double gain) const {
    if (m_reachable == 0) return 0;
    // Inside at gain k when k <= k_max, i.e. ln k_max >= ln k: the bins at or above ln k.
    const double t = (std::log(gain) + kLnMax) / kBin;
    const int first = int(std::clamp(std::ceil(t - 1e-9), 0.0, double(kBins)));
    uint64_t inside = 0;
    for (int b = first; b < kBins; ++b) inside += m_count[size_t(b)];
    return double(inside) / double(m_reachable);
}

std::optional<double> ExposureHistogram::auto_gain(double share) const {
    if (m_reachable == 0) return std::nullopt;
    // The (1 - share) quantile of k_max from below: the largest gain with `share` inside.
    const uint64_t allowed_outside = uint64_t(std::floor((1.0 - share) * double(m_reachable)));
    uint64_t below = 0;
    int b = 0;
    for (; b < kBins; ++b) {
        if (below + m_count[size_t(b)] > allowed_outside) break;
        below += m_count[size_t(b)];
    }
    // The lower edge of that bin: every pixel in it or above stays inside.
    const double k = std::exp(double(b) * kBin - kLnMax);
    return std::min(1.0, k);
}

std::unique_ptr<GamutCeiling> gamut_ceiling_for(const Inverter& inverter, bool build) {
    const double in_gamut = inverter.setup().inverse.in_gamut_de00;
    if (const auto& c = inverter.tables().cache) return std::make_unique<GamutCeiling>(*c, in_gamut);
    // The table inverse the cache is checked against (the bare encoder has none: make one).
    std::shared_ptr<const InverseMap> inverse = inverter.tables().inverse;
    if (!inverse) inverse = std::make_shared<const InverseMap>(inverter.forward_ptr(), inverter.setup().inverse);
    const std::string& table = inverter.setup().table_path;
    std::string why;
    if (auto c = load_usable_cache(*inverse, cache_path_for(table.empty() ? default_table_path() : table), why))
        return std::make_unique<GamutCeiling>(*c, in_gamut);
    if (!build) return nullptr;
    return std::make_unique<GamutCeiling>(load_or_build_full_cache(*inverse, table, inverter.setup().progress), in_gamut);
}

void add_to_exposure_histogram(const GamutCeiling& ceiling, const float* rgb, size_t n, ExposureHistogram& hist,
                               const float* mask) {
    // Per-thread counts, summed: integer counts do not depend on the split.
    std::vector<uint64_t> count(ExposureHistogram::kBins, 0);
    uint64_t* counts = count.data();
    uint64_t unreachable = 0;
#pragma omp parallel for schedule(static) reduction(+ : counts[:ExposureHistogram::kBins], unreachable)
    for (long i = 0; i < long(n); ++i) {
        if (mask && !(mask[i] > 0.5f)) continue;
        const int b = ExposureHistogram::bin_of_log(ceiling.max_log_gain(rgb + 3 * size_t(i)));
        if (b < 0) ++unreachable;
        else ++counts[b];
    }
    hist.add_counts(counts, unreachable);
}

void apply_exposure(float* rgb, size_t n, double gain) {
    if (gain == 1.0) return;
    const float k = float(gain);
#pragma omp parallel for schedule(static)
    for (long i = 0; i < long(3 * n); ++i) rgb[i] *= k;
}

std::string exposure_warning(const ExposureHistogram& hist) {
    if (hist.reachable() == 0) return "";
    const double inside = hist.share_inside(1.0);
    if (inside >= kWarnInsideShare) return "";
    const auto k = hist.auto_gain();
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "%.1f %% of the skin is brighter than any skin the model makes at its colour (out of gamut): the "
                  "input is probably not calibrated to reflectance; try --exposure auto (estimated gain %.3f)",
                  100.0 * (1.0 - inside), k ? *k : 1.0);
    return buf;
}

}  // namespace skinspace
