#include "mc/white_lanes.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mc/lane_math.h"
#include "mc/rng.h"
#include "mc/sampling.h"

namespace skinspace::mc::detail {

namespace {

constexpr int L = kLanes;
// Depth of an idle lane (its batch has no walks left): below every thickness, so it never
// widens the tally loop; `act` keeps it away from the faces.
constexpr double kFar = 1e30;
// Denominator floor of the tally's (t - z_lo) / (z_hi - z_lo): a horizontal segment (uz = 0)
// then gets share 0 or 1, as it should; len / kTiny cannot overflow for len < 1e8 cm.
constexpr double kTiny = 1e-300;

// Share of a segment [z_lo, z_hi] of length len (inv = len / (z_hi - z_lo)) at depth < t.
inline double above(double t, double z_lo, double inv, double len) {
    return std::min(std::max((t - z_lo) * inv, 0.0), len);
}

}  // namespace

namespace {

// The lane loops are the hot path: written as straight-line selects over fixed-size arrays
// so that GCC vectorises them (`#pragma omp simd`, -fopenmp-simd), once per ISA wrapper below
// (always_inline: the body is compiled inside each wrapper, with that wrapper's target).
template <class = void>
inline __attribute__((always_inline)) void batch_body(const WhiteRun& run, uint64_t seed, uint64_t stream,
                                                      uint64_t batch, uint64_t count, WhiteBatchOut& out) {
    const Medium& m = *run.medium;
    const double* t = run.thickness_cm;
    const size_t K = run.thickness_count;
    const double inv_mu_s = 1.0 / m.mu_s_per_cm;
    const double d = m.slab_thickness_cm;
    const double mu_min = run.mu_a_min_per_cm;
    const uint64_t max_events = run.max_events_per_walk;
    // Roulette: a walk plays once its bound w exp(-mu_min L) < threshold, i.e. once L exceeds
    // l_roulette = ln(w / threshold) / mu_min; surviving multiplies w by 1/p, which moves
    // l_roulette by ln(1/p) / mu_min.
    const double kInf = std::numeric_limits<double>::infinity();
    const double l_roulette_start = mu_min > 0 ? std::log(1.0 / run.roulette_threshold) / mu_min : kInf;
    const double l_roulette_step = mu_min > 0 ? std::log(1.0 / kRouletteSurvival) / mu_min : kInf;
    // Henyey-Greenstein inversion constants (HgSampler's form, branch-free).
    const bool iso = std::abs(m.g) < 1e-6;
    const double g = iso ? 0.5 : m.g;  // unused when isotropic
    const double hg_a = 1.0 + g * g, hg_b = 1.0 - g * g, hg_c = 1.0 - g, hg_d = 2.0 * g, hg_e = 0.5 / g;

    alignas(64) double z[L], uz[L], w[L], s[L], total[L], l_roulette[L];
    alignas(64) double zlo[L], zhi[L], inv[L], seg[L];
    alignas(64) uint64_t s0[L], s1[L], s2[L], s3[L], events[L];
    alignas(64) int64_t act[L], need_new[L], hit[L], past[L], dead[L], flag[L];
    std::vector<double> part(K * L, 0.0);  // [k * L + l]: path of lane l's walk at depth < t_k
    std::vector<double> full(K * L, 0.0);  // [k * L + l]: difference array of whole segments
    const double t_max = t[K - 1];

    for (int l = 0; l < L; ++l) {
        const Rng r(seed, stream, batch * L + uint64_t(l));
        uint64_t st[4];
        r.state(st);
        s0[l] = st[0], s1[l] = st[1], s2[l] = st[2], s3[l] = st[3];
    }
    auto lane_uniform = [&](int l) {
        return lane::uniform_from_bits(lane::xoshiro_next(s0[l], s1[l], s2[l], s3[l]));
    };
    uint64_t next_walk = 0;
    int running = 0;
    auto start_or_idle = [&](int l) {
        s[l] = 0.0, total[l] = 0.0, w[l] = 1.0, events[l] = 0, need_new[l] = 1, flag[l] = 0;
        for (size_t k = 0; k < K; ++k) part[k * L + size_t(l)] = full[k * L + size_t(l)] = 0.0;
        if (next_walk < count) {
            ++next_walk;
            ++running;
            act[l] = 1;
            z[l] = 0.0;
            uz[l] = m.launch == Launch::Normal ? 1.0 : std::sqrt(lane_uniform(l));
            l_roulette[l] = l_roulette_start;
        } else {
            act[l] = 0;
            z[l] = kFar;
            uz[l] = 0.0;
            l_roulette[l] = kInf;
        }
    };
    for (int l = 0; l < L; ++l) start_or_idle(l);
    auto finish = [&](int l) {
        out.events += events[l];
        --running;
        start_or_idle(l);
    };

    while (running > 0) {
        // Flight: three random words per lane and step (flight length, the two scattering
        // angles), drawn for every lane; a lane that does not use one discards it.
        alignas(64) double u_theta[L], u_phi[L];
#pragma omp simd
        for (int l = 0; l < L; ++l) {
            const double u_s = lane::uniform_from_bits(lane::xoshiro_next(s0[l], s1[l], s2[l], s3[l]));
            u_theta[l] = lane::uniform_from_bits(lane::xoshiro_next(s0[l], s1[l], s2[l], s3[l]));
            u_phi[l] = lane::uniform_from_bits(lane::xoshiro_next(s0[l], s1[l], s2[l], s3[l]));
            const double s_new = -lane::log_positive(1.0 - u_s) * inv_mu_s;
            const double sl = need_new[l] ? s_new : s[l];
            const double z0 = z[l], u = uz[l];
            const double z_end = z0 + u * sl;
            // Bitwise, not short-circuit, logic: no control flow for the vectoriser.
            const bool at_face = act[l] & (((u < 0.0) & (z_end <= 0.0)) | ((u > 0.0) & (z_end >= d)));
            hit[l] = at_face;
            s[l] = sl;
            need_new[l] = 1;
            zlo[l] = at_face ? kFar : std::min(z0, z_end);
            zhi[l] = zlo[l] < t_max ? std::max(z0, z_end) : -1.0;  // -1: no share anywhere
            inv[l] = sl / std::max(std::abs(z_end - z0), kTiny);
            seg[l] = at_face ? 0.0 : sl;
            total[l] += at_face ? 0.0 : sl;
            z[l] = at_face ? z0 : z_end;
        }
        // Path tally. Thicknesses at or above every lane's segment (t_k <= z_lo) get nothing;
        // those below every shallow lane's segment (t_k >= z_hi) get the whole segment, which
        // is added once to a difference array (resolved by a prefix sum when the walk ends);
        // only the thicknesses in between take the straddle formula (usually a few of K).
        double z_min = kFar, z_max = -1.0;
        for (int l = 0; l < L; ++l) {
            z_min = std::min(z_min, zlo[l]);
            z_max = std::max(z_max, zhi[l]);
        }
        size_t k0 = 0;
        while (k0 < K && t[k0] <= z_min) ++k0;
        size_t k1 = k0;
        while (k1 < K && t[k1] < z_max) ++k1;
        for (size_t k = k0; k < k1; ++k) {
            const double tk = t[k];
            double* pk = part.data() + k * L;
#pragma omp simd
            for (int l = 0; l < L; ++l) pk[l] += above(tk, zlo[l], inv[l], seg[l]);
        }
        if (k1 < K) {
            double* fk = full.data() + k1 * L;
#pragma omp simd
            for (int l = 0; l < L; ++l) fk[l] += zlo[l] < t_max ? seg[l] : 0.0;
        }
        // Russian roulette for the lanes whose bound fell below the threshold.
        int64_t any_past = 0;
#pragma omp simd reduction(| : any_past)
        for (int l = 0; l < L; ++l) {
            past[l] = act[l] & !hit[l] & (total[l] > l_roulette[l]);
            dead[l] = 0;
            any_past |= past[l];
        }
        if (any_past) {
#pragma omp simd
            for (int l = 0; l < L; ++l) {
                const double u = lane::uniform_from_bits(lane::xoshiro_next(s0[l], s1[l], s2[l], s3[l]));
                const bool die = past[l] & (u >= kRouletteSurvival);
                const bool survive = past[l] & !die;
                dead[l] = die;
                w[l] = survive ? w[l] / kRouletteSurvival : w[l];
                l_roulette[l] += survive ? l_roulette_step : 0.0;
            }
        }
        // Scattering event (the lanes still inside and alive): cosine of the polar angle into
        // u_theta (two loops, so that neither has a select on the loop-invariant `iso`).
        if (iso) {
#pragma omp simd
            for (int l = 0; l < L; ++l) u_theta[l] = 1.0 - 2.0 * u_theta[l];
        } else {
#pragma omp simd
            for (int l = 0; l < L; ++l) {
                const double sh = hg_b / (hg_c + hg_d * u_theta[l]);
                u_theta[l] = std::min(std::max((hg_a - sh * sh) * hg_e, -1.0), 1.0);
            }
        }
        int64_t any_flag = 0;
#pragma omp simd reduction(| : any_flag)
        for (int l = 0; l < L; ++l) {
            const int64_t live = act[l] & !hit[l] & !dead[l];
            events[l] += uint64_t(live);
            const int64_t capped = live & int64_t(events[l] >= max_events);
            const double new_uz = scatter_uz(uz[l], u_theta[l], cos_pi(u_phi[l]));
            uz[l] = (live & !capped) ? new_uz : uz[l];
            flag[l] = hit[l] ? 1 : dead[l] ? 2 : capped ? 3 : 0;
            any_flag |= flag[l];
        }
        if (!any_flag) continue;
        // Rare per-lane work, scalar: faces, roulette deaths, the cap; then refill the lane.
        for (int l = 0; l < L; ++l) {
            if (!act[l] || flag[l] == 0) continue;
            if (flag[l] == 2) { finish(l); continue; }
            if (flag[l] == 3) {
                ++out.capped;
                out.capped_bound += w[l] * std::exp(-mu_min * total[l]);
                finish(l);
                continue;
            }
            // At a face: the flight up to it, then Fresnel reflection or exit.
            const double z0 = z[l], u = uz[l];
            const double z1 = u < 0.0 ? 0.0 : d;
            const double dist = std::min(s[l], (z1 - z0) / u);
            const double lo = std::min(z0, z1);
            const double in = dist / std::max(std::abs(z1 - z0), kTiny);
            for (size_t k = 0; k < K; ++k) part[k * L + size_t(l)] += above(t[k], lo, in, dist);
            total[l] += dist;
            z[l] = z1;
            const bool reflect = m.boundary == Boundary::Fresnel && [&] {
                const double r = fresnel_reflectance(m.n_inside, m.n_outside, std::abs(u));
                return r > 0.0 && lane_uniform(l) < r;
            }();
            if (reflect) {
                uz[l] = -u;
                s[l] -= dist;
                need_new[l] = 0;  // the flight goes on
                continue;
            }
            const bool top = u < 0.0;
            std::vector<float>& wv = top ? out.weight : out.t_weight;
            std::vector<float>& tv = top ? out.path_total : out.t_path_total;
            std::vector<float>& ev = top ? out.path_epi : out.t_path_epi;
            wv.push_back(static_cast<float>(w[l]));
            tv.push_back(static_cast<float>(total[l]));
            double running = 0.0;
            for (size_t k = 0; k < K; ++k) {
                running += full[k * L + size_t(l)];
                ev.push_back(static_cast<float>(running + part[k * L + size_t(l)]));
            }
            finish(l);
        }
    }
}

__attribute__((target("avx512f"))) void batch_avx512(const WhiteRun& run, uint64_t seed, uint64_t stream,
                                                    uint64_t batch, uint64_t count, WhiteBatchOut& out) {
    batch_body(run, seed, stream, batch, count, out);
}

__attribute__((target("avx2"))) void batch_avx2(const WhiteRun& run, uint64_t seed, uint64_t stream,
                                                uint64_t batch, uint64_t count, WhiteBatchOut& out) {
    batch_body(run, seed, stream, batch, count, out);
}

void batch_baseline(const WhiteRun& run, uint64_t seed, uint64_t stream, uint64_t batch, uint64_t count,
                    WhiteBatchOut& out) {
    batch_body(run, seed, stream, batch, count, out);
}

}  // namespace

bool kernel_isa_supported(KernelIsa isa) {
    switch (isa) {
    case KernelIsa::Avx512: return __builtin_cpu_supports("avx512f");
    case KernelIsa::Avx2: return __builtin_cpu_supports("avx2");
    case KernelIsa::Baseline: return true;
    }
    return false;
}

KernelIsa best_kernel_isa() {
    static const KernelIsa best = kernel_isa_supported(KernelIsa::Avx512) ? KernelIsa::Avx512
                                  : kernel_isa_supported(KernelIsa::Avx2) ? KernelIsa::Avx2
                                                                          : KernelIsa::Baseline;
    return best;
}

void trace_white_batch_with(KernelIsa isa, const WhiteRun& run, uint64_t seed, uint64_t stream, uint64_t batch,
                            uint64_t count, WhiteBatchOut& out) {
    switch (isa) {
    case KernelIsa::Avx512: batch_avx512(run, seed, stream, batch, count, out); return;
    case KernelIsa::Avx2: batch_avx2(run, seed, stream, batch, count, out); return;
    case KernelIsa::Baseline: batch_baseline(run, seed, stream, batch, count, out); return;
    }
}

void trace_white_batch(const WhiteRun& run, uint64_t seed, uint64_t stream, uint64_t batch, uint64_t count,
                       WhiteBatchOut& out) {
    trace_white_batch_with(best_kernel_isa(), run, seed, stream, batch, count, out);
}

}  // namespace skinspace::mc::detail
