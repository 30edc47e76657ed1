#include "mc/white.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "mc/batching.h"
#include "mc/walk_common.h"

namespace skinspace::mc {

namespace {

struct BatchOut {
    std::vector<float> weight, path_total, path_epi;
    std::vector<float> t_weight, t_path_total, t_path_epi;
    uint64_t capped = 0;
    double capped_bound = 0;
    uint64_t events = 0;
};

// Path-length tally of one walk for K sorted thicknesses. It keeps the index of the current
// depth in the thickness list (m_k = number of t_k <= z), so a segment costs O(number of
// thicknesses it straddles), and a segment entirely deeper than the thickest layer (most of
// them) costs one compare. A segment entirely above t_k adds its whole length to every k' >= k:
// that is recorded once in a difference array (m_full) and resolved by a prefix sum when the
// walk exits; only the straddled thicknesses get a fractional share (m_part).
class PathTally {
public:
    explicit PathTally(const std::vector<double>& t)
        : m_t(t.data()), m_count(t.size()), m_full(t.size()), m_part(t.size()) {}

    // Start of a walk at depth 0.
    void reset() {
        std::fill(m_full.begin(), m_full.end(), 0.0);
        std::fill(m_part.begin(), m_part.end(), 0.0);
        m_total = 0.0;
        m_k = 0;
        while (m_k < m_count && m_t[m_k] <= 0.0) ++m_k;
    }

    // Segment from the current depth z0 to z1, of length len (>= |z1 - z0|).
    void add(double z0, double z1, double len) {
        m_total += len;
        if (m_k == m_count && z1 >= m_t[m_count - 1]) return;
        size_t k1 = m_k;
        if (z1 > z0) {
            while (k1 < m_count && m_t[k1] <= z1) ++k1;
        } else {
            while (k1 > 0 && m_t[k1 - 1] > z1) --k1;
        }
        const size_t k_lo = std::min(m_k, k1), k_full = std::max(m_k, k1);
        if (k_full < m_count) m_full[k_full] += len;
        if (k_lo < k_full) {
            // z is linear along the segment, so the share above t_k is
            // (t_k - z_lo) / (z_hi - z_lo); k_lo < k_full implies z_hi > z_lo.
            const double z_lo = std::min(z0, z1);
            const double scale = len / (std::max(z0, z1) - z_lo);
            for (size_t k = k_lo; k < k_full; ++k) m_part[k] += (m_t[k] - z_lo) * scale;
        }
        m_k = k1;
    }

    double total() const { return m_total; }

    void append(std::vector<float>& path_epi) const {
        double running = 0.0;
        for (size_t k = 0; k < m_count; ++k) {
            running += m_full[k];
            path_epi.push_back(static_cast<float>(running + m_part[k]));
        }
    }

private:
    const double* m_t;
    size_t m_count;
    std::vector<double> m_full, m_part;
    double m_total = 0.0;
    size_t m_k = 0;
};

void validate_thicknesses(const std::vector<double>& t) {
    if (t.empty()) throw std::invalid_argument("mc: thickness_cm is empty; give at least one epidermis thickness");
    for (size_t k = 0; k < t.size(); ++k) {
        if (!(t[k] >= 0) || !std::isfinite(t[k]) || (k > 0 && t[k] < t[k - 1])) {
            std::ostringstream msg;
            msg.precision(17);
            msg << "mc: thickness_cm[" << k << "] = " << t[k]
                << " is invalid; thicknesses must be finite, >= 0 cm and non-decreasing";
            throw std::invalid_argument(msg.str());
        }
    }
}

// Path length at which w exp(-mu_a_min L) falls below the roulette threshold.
double roulette_path(double w, double mu_a_min) {
    return mu_a_min > 0 ? std::log(w / kRouletteThreshold) / mu_a_min
                        : std::numeric_limits<double>::infinity();
}

template <class T>
void append(std::vector<T>& dst, const std::vector<T>& src) {
    dst.insert(dst.end(), src.begin(), src.end());
}

}  // namespace

WhiteWalks trace_white(const Medium& m, const std::vector<double>& thickness_cm,
                       double mu_a_min, uint64_t walks, uint64_t seed, uint64_t stream,
                       const WalkLimits& limits) {
    validate(m);
    validate_thicknesses(thickness_cm);
    require_non_negative_finite(mu_a_min, "mu_a_min_per_cm");
    require_walks(walks);

    const double inv_mu_s = 1.0 / m.mu_s_per_cm;
    const double d = m.slab_thickness_cm;
    const HgSampler hg(m.g);
    const uint64_t max_events = limits.max_events_per_walk;
    std::vector<BatchOut> slots(batch_count(walks));

    for_each_batch(walks, [&](uint64_t b, uint64_t, uint64_t count) {
        Rng rng(seed, stream, b);
        BatchOut& out = slots[b];
        PathTally path(thickness_cm);
        // Reserve for every walk of the batch exiting at the top (the common outcome) so the
        // loop never reallocates; the memory is released when the batch is merged.
        out.weight.reserve(count);
        out.path_total.reserve(count);
        out.path_epi.reserve(count * thickness_cm.size());
        for (uint64_t i = 0; i < count; ++i) {
            path.reset();
            double z = 0.0, uz = detail::launch_uz(m.launch, rng), w = 1.0;
            double l_roulette = roulette_path(w, mu_a_min);
            uint64_t events = 0;
            for (;;) {
                double s = -std::log(rng.uniform_open0()) * inv_mu_s;
                int exit_face = 0;  // 0 none, 1 top, 2 bottom
                for (;;) {
                    // Decided without a division: the common case (the flight ends inside)
                    // costs one multiply-add.
                    const double z_end = z + uz * s;
                    const bool hits_top = uz < 0.0 && z_end <= 0.0;
                    if (!hits_top && !(uz > 0.0 && z_end >= d)) {
                        path.add(z, z_end, s);
                        z = z_end;
                        break;
                    }
                    const double z1 = hits_top ? 0.0 : d;
                    const double dist = std::min(s, (z1 - z) / uz);
                    path.add(z, z1, dist);
                    z = z1;
                    s -= dist;
                    if (detail::reflects(m, uz, rng)) { uz = -uz; continue; }
                    exit_face = uz < 0.0 ? 1 : 2;
                    break;
                }
                if (exit_face == 1) {
                    out.weight.push_back(static_cast<float>(w));
                    out.path_total.push_back(static_cast<float>(path.total()));
                    path.append(out.path_epi);
                    break;
                }
                if (exit_face == 2) {
                    out.t_weight.push_back(static_cast<float>(w));
                    out.t_path_total.push_back(static_cast<float>(path.total()));
                    path.append(out.t_path_epi);
                    break;
                }
                if (path.total() > l_roulette) {
                    if (rng.uniform() >= kRouletteSurvival) break;
                    w /= kRouletteSurvival;
                    l_roulette = roulette_path(w, mu_a_min);
                }
                if (++events >= max_events) {
                    ++out.capped;
                    out.capped_bound += w * std::exp(-mu_a_min * path.total());
                    break;
                }
                uz = detail::scatter(uz, hg, rng);
            }
            out.events += events;
        }
    });

    WhiteWalks result;
    result.thickness_cm = thickness_cm;
    result.walks_launched = walks;
    result.mu_a_min_per_cm = mu_a_min;
    size_t n_r = 0, n_t = 0;
    for (const BatchOut& s : slots) {
        n_r += s.weight.size();
        n_t += s.t_weight.size();
    }
    const size_t K = thickness_cm.size();
    result.weight.reserve(n_r);
    result.path_total_cm.reserve(n_r);
    result.path_epi_cm.reserve(n_r * K);
    result.transmitted_weight.reserve(n_t);
    result.transmitted_path_total_cm.reserve(n_t);
    result.transmitted_path_epi_cm.reserve(n_t * K);
    for (BatchOut& s : slots) {
        append(result.weight, s.weight);
        append(result.path_total_cm, s.path_total);
        append(result.path_epi_cm, s.path_epi);
        append(result.transmitted_weight, s.t_weight);
        append(result.transmitted_path_total_cm, s.t_path_total);
        append(result.transmitted_path_epi_cm, s.t_path_epi);
        result.walks_capped += s.capped;
        result.capped_bound_sum += s.capped_bound;
        result.scatter_events += s.events;
        s = BatchOut{};  // release the batch's memory as soon as it is copied
    }
    return result;
}

namespace {

detail::Moments reweight(const std::vector<float>& weight, const std::vector<float>& total,
                         const std::vector<float>& epi, size_t K, size_t k, double mu_epi,
                         double mu_derm) {
    detail::Moments m;
    for (size_t i = 0; i < weight.size(); ++i) {
        const double l_epi = epi[i * K + k];
        const double l_derm = std::max(0.0, static_cast<double>(total[i]) - l_epi);
        m.add(weight[i] * std::exp(-mu_epi * l_epi - mu_derm * l_derm));
    }
    return m;
}

}  // namespace

Estimate reweight_white(const WhiteWalks& ww, size_t k, double mu_a_epi, double mu_a_derm) {
    const size_t K = ww.thickness_cm.size();
    if (k >= K) {
        std::ostringstream msg;
        msg << "mc: thickness index k = " << k << " is invalid; valid range: [0, " << K << ")";
        throw std::invalid_argument(msg.str());
    }
    require_non_negative_finite(mu_a_epi, "mu_a_epi_per_cm");
    require_non_negative_finite(mu_a_derm, "mu_a_derm_per_cm");
    require_walks(ww.walks_launched);

    Estimate e;
    const double n = static_cast<double>(ww.walks_launched);
    detail::mean_and_stderr(reweight(ww.weight, ww.path_total_cm, ww.path_epi_cm, K, k, mu_a_epi, mu_a_derm),
                            n, e.R, e.R_stderr);
    detail::mean_and_stderr(reweight(ww.transmitted_weight, ww.transmitted_path_total_cm,
                                     ww.transmitted_path_epi_cm, K, k, mu_a_epi, mu_a_derm),
                            n, e.T, e.T_stderr);
    e.walks = ww.walks_launched;
    e.walks_capped = ww.walks_capped;
    e.R_cap_bias_bound = ww.capped_bound_sum / n;
    e.scatter_events = ww.scatter_events;
    return e;
}

}  // namespace skinspace::mc
