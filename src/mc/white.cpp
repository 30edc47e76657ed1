#include "mc/white.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "mc/batching.h"
#include "mc/walk_common.h"
#include "mc/white_lanes.h"

namespace skinspace::mc {

namespace {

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
    if (!(limits.white_roulette_threshold > 0.0 && limits.white_roulette_threshold < 1.0)) {
        std::ostringstream msg;
        msg.precision(17);
        msg << "mc: white_roulette_threshold = " << limits.white_roulette_threshold
            << " is invalid; valid range: (0, 1) (default " << kWhiteRouletteThreshold << ")";
        throw std::invalid_argument(msg.str());
    }

    detail::WhiteRun run;
    run.medium = &m;
    run.thickness_cm = thickness_cm.data();
    run.thickness_count = thickness_cm.size();
    run.mu_a_min_per_cm = mu_a_min;
    run.max_events_per_walk = limits.max_events_per_walk;
    run.roulette_threshold = limits.white_roulette_threshold;
    std::vector<detail::WhiteBatchOut> slots(batch_count(walks));
    for_each_batch(walks, [&](uint64_t b, uint64_t, uint64_t count) {
        detail::WhiteBatchOut& out = slots[b];
        // Reserve for every walk of the batch exiting at the top (the common outcome) so the
        // kernel never reallocates; the memory is released when the batch is merged.
        out.weight.reserve(count);
        out.path_total.reserve(count);
        out.path_epi.reserve(count * thickness_cm.size());
        detail::trace_white_batch(run, seed, stream, b, count, out);
    });

    WhiteWalks result;
    result.thickness_cm = thickness_cm;
    result.walks_launched = walks;
    result.mu_a_min_per_cm = mu_a_min;
    size_t n_r = 0, n_t = 0;
    for (const detail::WhiteBatchOut& s : slots) {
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
    for (detail::WhiteBatchOut& s : slots) {
        append(result.weight, s.weight);
        append(result.path_total_cm, s.path_total);
        append(result.path_epi_cm, s.path_epi);
        append(result.transmitted_weight, s.t_weight);
        append(result.transmitted_path_total_cm, s.t_path_total);
        append(result.transmitted_path_epi_cm, s.t_path_epi);
        result.walks_capped += s.capped;
        result.capped_bound_sum += s.capped_bound;
        result.scatter_events += s.events;
        s = detail::WhiteBatchOut{};  // release the batch's memory as soon as it is copied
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
