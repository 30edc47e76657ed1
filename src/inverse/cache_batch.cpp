#include "inverse/cache_batch.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <unordered_map>
#include <vector>

#include "color/ciede2000.h"
#include "color/ciede2000_batch.h"
#include "color/cielab.h"
#include "color/srgb.h"
#include "core/color_key.h"

namespace skinspace {

void invert_with_cache(const InverseMap& inverse, const RgbCache& cache, CacheRefine refine, const float* rgb,
                       size_t n, InverseResult* out, double refine_above_de00, InverterStats* stats,
                       uint8_t* outcome) {
    if (n == 0) return;
    // Scratch reused across calls (a texture calls once a strip): fresh vectors every strip
    // cost more in page faults than the lookups themselves.
    // (References taken here: inside the OpenMP regions below a thread_local name would
    // resolve to each worker's own, empty, instance.)
    struct Scratch {
        std::vector<CacheSample> samples;
        std::vector<float> unc;
        std::vector<size_t> hits, slow;
        std::vector<SkinParams> params;
        std::vector<ForwardColor> colors;
        std::vector<uint8_t> taken;
        std::vector<float> xyz, residual;
    };
    thread_local Scratch scratch;
    auto& samples = scratch.samples;
    auto& unc = scratch.unc;
    auto& hits = scratch.hits;
    auto& slow = scratch.slow;
    auto& params = scratch.params;
    auto& colors = scratch.colors;
    auto& taken = scratch.taken;
    auto& xyz = scratch.xyz;
    auto& residual = scratch.residual;
    samples.resize(n);
    unc.resize(n * size_t(kFitDims));
    cache.lookup_batch(rgb, n, samples.data(), unc.data());
    hits.clear();
    for (size_t i = 0; i < n; ++i)
        if (samples[i].flags & kCacheHit) hits.push_back(i);

    // The true residual of every hit's interpolated solution.
    const ForwardMap& forward = inverse.forward();
    const double in_gamut_de00 = inverse.options().in_gamut_de00;
    params.resize(hits.size());
#pragma omp parallel for schedule(static)
    for (size_t j = 0; j < hits.size(); ++j) {
        const float* p = samples[hits[j]].params;
        params[j] = SkinParams{p[0], p[1], p[2], p[3], p[4]};
    }
    colors.resize(hits.size());
    if (refine != CacheRefine::always) forward.colors(params.data(), params.size(), colors.data());
    taken.assign(n, 0);
    if (refine != CacheRefine::always) {
        // Residuals in one vectorised float batch (color/ciede2000_batch.h; within 1e-4 dE00 of
        // the double path): XYZ of the input and of o * the fitted colour, structure of arrays.
        const size_t m = hits.size();
        xyz.resize(6 * m);
        float* x1 = xyz.data();
        float* y1 = x1 + m;
        float* z1 = y1 + m;
        float* x2 = z1 + m;
        float* y2 = x2 + m;
        float* z2 = y2 + m;
        const Eigen::Matrix3f to_xyz = linear_srgb_to_xyz_matrix().cast<float>();
        const Eigen::Vector3d wd = forward.white_xyz();
        const float white[3] = {float(wd[0]), float(wd[1]), float(wd[2])};
#pragma omp parallel for schedule(static, 1024)
        for (long jj = 0; jj < long(m); ++jj) {
            const size_t j = size_t(jj), i = hits[j];
            const CacheSample& s = samples[i];
            const Eigen::Vector3f t = to_xyz * Eigen::Vector3f(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
            x1[j] = t[0];
            y1[j] = t[1];
            z1[j] = t[2];
            x2[j] = s.occlusion * float(colors[j].xyz[0]);
            y2[j] = s.occlusion * float(colors[j].xyz[1]);
            z2[j] = s.occlusion * float(colors[j].xyz[2]);
        }
        residual.resize(m);
        constexpr long kChunk = 4096;
#pragma omp parallel for schedule(static)
        for (long c = 0; c < (long(m) + kChunk - 1) / kChunk; ++c) {
            const size_t j0 = size_t(c * kChunk), len = std::min(size_t(kChunk), m - j0);
            ciede2000_xyz_batch(x1 + j0, y1 + j0, z1 + j0, x2 + j0, y2 + j0, z2 + j0, len, white, residual.data() + j0);
        }
#pragma omp parallel for schedule(static, 1024)
        for (long jj = 0; jj < long(m); ++jj) {
            const size_t j = size_t(jj), i = hits[j];
            const CacheSample& s = samples[i];
            InverseResult& r = out[i];
            r.params = params[j];
            r.occlusion = s.occlusion;
            const bool positive = rgb[3 * i] > 0 && rgb[3 * i + 1] > 0 && rgb[3 * i + 2] > 0;
            set_residual(r, double(residual[j]), positive, in_gamut_de00);
            const float* u = &unc[i * size_t(kFitDims)];
            for (int d = 0; d < kParamCount; ++d) r.uncertainty[size_t(d)] = u[d];
            r.occlusion_uncertainty = u[kParamCount];
            const bool trusted = (s.flags & kCacheTrusted) && !(s.flags & kCacheEdge);
            taken[i] = refine == CacheRefine::never || trusted || r.residual_de00 <= refine_above_de00;
        }
    }
    slow.clear();
    for (size_t i = 0; i < n; ++i)
        if (!taken[i]) slow.push_back(i);
    if (outcome) {
        for (size_t i = 0; i < n; ++i) outcome[i] = taken[i] ? kCacheOutcomeTaken : kCacheOutcomeRefined;
        for (size_t i = 0; i < n; ++i)
            if (!(samples[i].flags & kCacheHit)) outcome[i] = kCacheOutcomeMissed;
    }
    if (stats) {
        stats->colors += n;
        stats->taken += n - slow.size();
        stats->misses += n - hits.size();
    }

    // Slow: each distinct colour once.
    if (slow.empty()) return;
    std::vector<size_t> unique;
    std::vector<size_t> first(slow.size());
    {
        std::unordered_map<ColorKey, size_t, ColorKeyHash> seen;
        seen.reserve(slow.size());
        for (size_t j = 0; j < slow.size(); ++j) {
            auto [it, inserted] = seen.emplace(ColorKey::of(rgb + 3 * slow[j]), slow[j]);
            if (inserted) unique.push_back(slow[j]);
            first[j] = it->second;
        }
    }
    // Several fits in parallel: build the fit's lazy pieces first, on every thread (inverse_map.h).
    if (unique.size() > 1) inverse.warm_up();
#pragma omp parallel for schedule(dynamic, 16)
    for (long jj = 0; jj < long(unique.size()); ++jj) {
        const size_t i = unique[size_t(jj)];
        out[i] = cache.invert(inverse, Eigen::Vector3d(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]), refine, true);
    }
    for (size_t j = 0; j < slow.size(); ++j)
        if (first[j] != slow[j]) out[slow[j]] = out[first[j]];
    if (stats) stats->refined_distinct += unique.size();
}

}  // namespace skinspace
