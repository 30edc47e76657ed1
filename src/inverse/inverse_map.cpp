#include "inverse/inverse_map.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <unordered_map>

#include "core/color_key.h"

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/srgb.h"
#include "core/checksum.h"

namespace skinspace {

namespace {
// Floor of a channel before ln() in the log-RGB feature: 1e-6 is 120 dB below white, far
// darker than any table colour, so it only keeps zero / negative inputs finite.
constexpr double kLogFloor = 1e-6;
// Share of the mean ln channel (log luminance) kept in the chroma feature. 0 would make the
// search blind to brightness; a little of it prefers, among nodes of the right chromaticity,
// those that need an occlusion near 1, and breaks ties deterministically.
constexpr double kChromaLuminanceWeight = 0.05;
}  // namespace

KnnSpace parse_knn_space(const std::string& n) {
    if (n == "linear_rgb") return KnnSpace::linear_rgb;
    if (n == "log_rgb") return KnnSpace::log_rgb;
    if (n == "lab") return KnnSpace::lab;
    if (n == "chroma") return KnnSpace::chroma;
    throw std::invalid_argument("kNN space '" + n + "' is not one of: linear_rgb, log_rgb, lab, chroma");
}

const char* knn_space_name(KnnSpace s) {
    switch (s) {
        case KnnSpace::linear_rgb: return "linear_rgb";
        case KnnSpace::log_rgb: return "log_rgb";
        case KnnSpace::lab: return "lab";
        case KnnSpace::chroma: return "chroma";
    }
    return "?";
}

Eigen::Vector3f InverseMap::feature(const Eigen::Vector3d& rgb) const {
    switch (m_options.knn_space) {
        case KnnSpace::linear_rgb: return rgb.cast<float>();
        case KnnSpace::log_rgb: return rgb.cwiseMax(kLogFloor).array().log().matrix().cast<float>();
        case KnnSpace::lab: return xyz_to_lab(linear_srgb_to_xyz(rgb), m_forward->white_xyz()).cast<float>();
        case KnnSpace::chroma: {
            Eigen::Vector3d l = rgb.cwiseMax(kLogFloor).array().log().matrix();
            double m = l.mean();
            Eigen::Vector3d f = l.array() - (1.0 - kChromaLuminanceWeight) * m;
            return f.cast<float>();
        }
    }
    return rgb.cast<float>();
}

InverseMap::InverseMap(std::shared_ptr<const ForwardMap> forward, InverseOptions options)
    : m_forward(std::move(forward)),
      m_options(m_forward ? resolve_prior(m_forward->table(), std::move(options)) : std::move(options)),
      m_identity(inverse_identity(m_options)) {
    if (!m_forward) throw std::invalid_argument("InverseMap: null forward map");
    if (m_options.k < 1) throw std::invalid_argument("InverseMap: k = " + std::to_string(m_options.k) + ", must be >= 1");
    if (m_options.occlusion_levels.empty()) throw std::invalid_argument("InverseMap: no occlusion levels");
    for (double o : m_options.occlusion_levels)
        if (!(o > 0 && o <= 1))
            throw std::invalid_argument("InverseMap: occlusion level " + std::to_string(o) + " outside (0, 1]");
    if (!m_options.prior.fit_occlusion && m_options.knn_space == KnnSpace::chroma)
        m_options.knn_space = KnnSpace::log_rgb;  // o = 1: the search needs the brightness
    // Occlusion levels are for the spaces that see brightness; in chroma space every level of a
    // node would be the same point, and the candidate's o is computed in closed form instead.
    if (!m_options.prior.fit_occlusion || m_options.knn_space == KnnSpace::chroma)
        m_options.occlusion_levels = {1.0};
    // Per node, the warped coordinates, natural values and mean ln channel are computed where
    // a fit or the uncertainty needs them (node_u(), node_value(), node_ln_mean(): k nodes a
    // colour), not stored: for lut/default.h5 the arrays were 18 MB, filled at every start.
    // The index's points (a feature per node and occlusion level): on first use (index()).

    // Start grid: melanin x blood at the prior's centre for the other three, indexed by
    // chromaticity (ln RGB minus its mean), so the start of the staged fit is found by the
    // colour's chromaticity alone, the same way for every colour.
    FitVector c = prior_center(*m_forward, m_options.prior);
    std::vector<float> spts;
    for (int i = 0; i < kStartGrid; ++i)
        for (int j = 0; j < kStartGrid; ++j) {
            FitVector x = c;
            x[0] = m_forward->u_min(0) + (m_forward->u_max(0) - m_forward->u_min(0)) * i / (kStartGrid - 1);
            x[2] = m_forward->u_min(2) + (m_forward->u_max(2) - m_forward->u_min(2)) * j / (kStartGrid - 1);
            WarpedParams u;
            for (int d = 0; d < kParamCount; ++d) u[d] = x[d];
            Eigen::Vector3d xyz = m_forward->xyz_warped(u);
            Eigen::Vector3d l = xyz_to_linear_srgb(xyz).cwiseMax(kLogFloor).array().log().matrix();
            double m = l.mean();
            for (int k = 0; k < 3; ++k) spts.push_back(float(l[k] - m));
            x[kParamCount] = 0;
            m_start_x.push_back(x);
            m_start_xyz.push_back(xyz);
            m_start_ln_mean.push_back(m);
        }
    m_start_index = std::make_unique<KnnIndex>(std::move(spts));
}

WarpedParams InverseMap::node_u(size_t node) const {
    const SkinTable& t = m_forward->table();
    WarpedParams u;
    size_t rest = node;
    for (int d = kParamCount - 1; d >= 0; --d) {
        int nd = t.grid.axes[d].nodes;
        size_t i = rest % size_t(nd);
        rest /= size_t(nd);
        u[d] = m_forward->u_min(d) + (m_forward->u_max(d) - m_forward->u_min(d)) * double(i) / (nd - 1);
    }
    return u;
}

std::array<double, kParamCount> InverseMap::node_value(size_t node) const {
    return params_to_array(m_forward->from_warped(node_u(node)));
}

double InverseMap::node_ln_mean(size_t node) const {
    const SkinTable& t = m_forward->table();
    Eigen::Vector3d rgb(t.rgb_linear[3 * node], t.rgb_linear[3 * node + 1], t.rgb_linear[3 * node + 2]);
    return double(float(rgb.cwiseMax(kLogFloor).array().log().mean()));
}

const KnnIndex& InverseMap::index() const {
    std::call_once(m_index_once, [this] {
        const SkinTable& t = m_forward->table();
        const size_t n = t.nodes(), L = m_options.occlusion_levels.size();
        std::vector<float> pts(3 * n * L);
        for (size_t node = 0; node < n; ++node) {
            const Eigen::Vector3d rgb(t.rgb_linear[3 * node], t.rgb_linear[3 * node + 1], t.rgb_linear[3 * node + 2]);
            for (size_t j = 0; j < L; ++j) {
                const Eigen::Vector3f f = feature(m_options.occlusion_levels[j] * rgb);
                for (int c = 0; c < 3; ++c) pts[3 * (node * L + j) + c] = f[c];
            }
        }
        m_index = std::make_unique<KnnIndex>(std::move(pts));
    });
    return *m_index;
}

const PosteriorStart* InverseMap::posterior() const {
    if (!(m_options.posterior.enabled && m_options.prior.fit_occlusion)) return nullptr;
    std::call_once(m_posterior_once, [this] {
        m_posterior = std::make_unique<PosteriorStart>(*m_forward, m_options.prior, m_options.posterior);
    });
    return m_posterior.get();
}

void InverseMap::warm_up() const {
    index();
    posterior();
}

FitPrior InverseMap::fit_prior(const Eigen::Vector3d& rgb, FitVector& x0, FitVector* sd, bool& anchored) const {
    const PosteriorStart* posterior_start = posterior();
    anchored = posterior_start && posterior_start->estimate(rgb, x0, sd);
    if (anchored) {
        FitPrior p = m_options.prior;
        for (int d = 0; d < kParamCount; ++d)
            p.center_value[d] = warp_inverse(m_forward->table().grid.axes[d].warp, x0[d]);
        p.weight = m_options.anchor_weight;
        p.occlusion_center = std::exp(x0[kParamCount]);
        p.occlusion_weight = m_options.anchor_occlusion_weight;
        p.staged = false;
        return p;
    }
    return m_options.prior;
}

InverseResult InverseMap::finish(const Eigen::Vector3d& rgb, const Eigen::Vector3d& lab_target,
                                 const FitResult& fit, bool valid) const {
    InverseResult r;
    WarpedParams u;
    for (int d = 0; d < kParamCount; ++d) u[d] = fit.x[d];
    r.params = m_forward->from_warped(u);
    r.occlusion = std::exp(fit.x[kParamCount]);
    set_residual(r, ciede2000(fit.lab, lab_target), valid && rgb.minCoeff() > 0, m_options.in_gamut_de00);
    return r;
}

uint64_t inverse_identity(const InverseOptions& o) {
    uint64_t h = kFnvOffset;
    auto add = [&h](const auto& v) { h = fnv1a64(&v, sizeof v, h); };
    add(kInverseAlgorithmVersion);
    add(int(o.knn_space));
    add(o.k);
    for (double v : o.occlusion_levels) add(v);
    const FitPrior& p = o.prior;
    add(p.center_value);
    add(p.weight);
    add(p.occlusion_weight);
    add(p.occlusion_center);
    add(p.min_occlusion);
    add(p.fit_occlusion);
    add(p.staged);
    add(p.stage_two_de76);
    add(p.typical_min);
    add(p.typical_max);
    add(p.typical_min_occlusion);
    add(p.outside_weight);
    add(p.closure_de76);
    add(p.closure_prior_scale);
    add(o.max_iterations);
    add(o.in_gamut_de00);
    add(o.fallback_de00);
    add(o.uncertainty);
    add(o.uncertainty_de00);
    const PosteriorOptions& q = o.posterior;
    add(q.enabled);
    add(q.samples);
    add(q.seed);
    add(q.occlusion_min);
    add(q.unoccluded_fraction);
    add(q.chroma_cells);
    add(int(o.prior_source));
    add(o.unoccluded_override);
    add(q.brightness_cells);
    add(q.blur_cells);
    add(q.min_weight);
    add(o.anchor_weight);
    add(o.anchor_occlusion_weight);
    return h;
}

FitPrior InverseMap::prior_for(const Eigen::Vector3d& rgb) const {
    FitVector x0;
    bool anchored = false;
    return fit_prior(rgb, x0, nullptr, anchored);
}

InverseResult InverseMap::invert_from(const Eigen::Vector3d& rgb, const FitVector& x0) const {
    Eigen::Vector3d lab = xyz_to_lab(linear_srgb_to_xyz(rgb), m_forward->white_xyz());
    FitResult fit = refine_fit(*m_forward, lab, x0, prior_for(rgb), m_options.max_iterations);
    return finish(rgb, lab, fit, true);
}

InverseResult InverseMap::invert_near(const Eigen::Vector3d& rgb, const FitVector& x0, double near_weight) const {
    Eigen::Vector3d lab = xyz_to_lab(linear_srgb_to_xyz(rgb), m_forward->white_xyz());
    // options().prior, not prior_for(rgb): the fit takes only the box from it (min_occlusion,
    // fit_occlusion; the same in both), so no posterior lookup per refit.
    FitResult fit = nearest_fit(*m_forward, lab, x0, m_options.prior, near_weight, m_options.max_iterations);
    return finish(rgb, lab, fit, true);
}

void InverseMap::add_uncertainty(const Eigen::Vector3d& xyz_target, const Eigen::Vector3d& lab_target,
                                 const size_t* idx, size_t k, InverseResult& r) const {
    const SkinTable& t = m_forward->table();
    double sw = 0;
    std::array<double, kFitDims> s1{}, s2{}, u1{}, u2{};
    for (size_t i = 0; i < k; ++i) {
        size_t node = node_of(idx[i]);
        Eigen::Vector3d xyz(t.xyz[3 * node], t.xyz[3 * node + 1], t.xyz[3 * node + 2]);
        double o = m_options.prior.fit_occlusion
                       ? std::clamp(xyz_target[1] / xyz[1], m_options.prior.min_occlusion, 1.0)
                       : 1.0;
        double de = ciede2000(xyz_to_lab(o * xyz, m_forward->white_xyz()), lab_target);
        double w = std::exp(-0.5 * de * de / (m_options.uncertainty_de00 * m_options.uncertainty_de00));
        const std::array<double, kParamCount> a = node_value(node);
        for (int d = 0; d < kParamCount; ++d) {
            s1[d] += w * a[d];
            s2[d] += w * a[d] * a[d];
            u1[d] += a[d];
            u2[d] += a[d] * a[d];
        }
        s1[kParamCount] += w * o;
        s2[kParamCount] += w * o * o;
        u1[kParamCount] += o;
        u2[kParamCount] += o * o;
        sw += w;
    }
    // No neighbour within ~3 uncertainty_de00: the weights underflow; the unweighted spread of
    // the k neighbours is then the honest (large) answer.
    bool weighted = sw > 1e-6;
    double norm = weighted ? sw : double(k);
    for (int d = 0; d < kFitDims; ++d) {
        double m1 = (weighted ? s1[d] : u1[d]) / norm, m2 = (weighted ? s2[d] : u2[d]) / norm;
        double sd = std::sqrt(std::max(m2 - m1 * m1, 0.0));
        if (d < kParamCount) r.uncertainty[d] = sd;
        else r.occlusion_uncertainty = sd;
    }
}

FitVector InverseMap::select_start(const Eigen::Vector3d& rgb, const Eigen::Vector3d& lab_target,
                                   const size_t* idx, size_t k, const FitPrior& prior) const {
    const SkinTable& t = m_forward->table();
    double ln_o_min = prior.fit_occlusion ? std::log(prior.min_occlusion) : 0.0;
    double ln_q = rgb.cwiseMax(kLogFloor).array().log().mean();
    FitVector best = FitVector::Zero();
    double best_cost = INFINITY;
    const double closure_scale =
        prior.closure_prior_scale > 0 && prior.closure_prior_scale <= 1 ? prior.closure_prior_scale : 1.0;
    for (size_t i = 0; i < k; ++i) {
        size_t node = node_of(idx[i]);
        FitVector x;
        const WarpedParams u = node_u(node);
        for (int d = 0; d < kParamCount; ++d) x[d] = u[d];
        // Least-squares grey factor in ln RGB, clamped to the box of ln o.
        x[kParamCount] = std::clamp(ln_q - node_ln_mean(node), ln_o_min, 0.0);
        Eigen::Vector3d xyz(t.xyz[3 * node], t.xyz[3 * node + 1], t.xyz[3 * node + 2]);
        // Ranked as the fit ranks its results (refine.h): closure first, so that the wall does
        // not steer the fallback away from the nodes that match the colour.
        double c = (xyz_to_lab(std::exp(x[kParamCount]) * xyz, m_forward->white_xyz()) - lab_target).squaredNorm() /
                       closure_scale +
                   prior_cost(*m_forward, prior, x);
        // Strict <: on a tie the nearer neighbour (lower rank) wins, deterministically.
        if (c < best_cost) {
            best_cost = c;
            best = x;
        }
    }
    return best;
}

FitVector InverseMap::grid_start(const Eigen::Vector3d& rgb, const Eigen::Vector3d& lab_target) const {
    const FitPrior& prior = m_options.prior;
    Eigen::Vector3d l = rgb.cwiseMax(kLogFloor).array().log().matrix();
    double ln_q = l.mean();
    Eigen::Vector3f q = (l.array() - ln_q).matrix().cast<float>();
    constexpr size_t kStartK = 4;
    size_t idx[kStartK];
    float dist_sqr[kStartK];
    size_t k = m_start_index->knn(q.data(), kStartK, idx, dist_sqr);
    double ln_o_min = prior.fit_occlusion ? std::log(prior.min_occlusion) : 0.0;
    FitVector best = m_start_x[idx[0]];
    double best_cost = INFINITY;
    for (size_t i = 0; i < k; ++i) {
        FitVector x = m_start_x[idx[i]];
        x[kParamCount] = std::clamp(ln_q - m_start_ln_mean[idx[i]], ln_o_min, 0.0);
        double c = (xyz_to_lab(std::exp(x[kParamCount]) * m_start_xyz[idx[i]], m_forward->white_xyz()) - lab_target)
                       .squaredNorm() +
                   prior_cost(*m_forward, prior, x);
        if (c < best_cost) {  // strict <: ties go to the nearer chromaticity, deterministically
            best_cost = c;
            best = x;
        }
    }
    return best;
}

InverseResult InverseMap::invert(const Eigen::Vector3d& rgb) const {
    if (!rgb.allFinite()) {
        InverseResult r;
        r.params = array_to_params(m_options.prior.center_value);
        r.occlusion = 1;
        r.residual_de00 = kInvalidResidual;
        r.in_gamut = false;
        return r;
    }
    Eigen::Vector3d xyz = linear_srgb_to_xyz(rgb);
    Eigen::Vector3d lab = xyz_to_lab(xyz, m_forward->white_xyz());
    FitVector x0, sd;
    bool anchored = false;
    FitPrior prior = fit_prior(rgb, x0, m_options.uncertainty ? &sd : nullptr, anchored);
    if (!anchored) x0 = grid_start(rgb, lab);  // no posterior for this colour: the start grid
    FitResult fit = refine_fit(*m_forward, lab, x0, prior, m_options.max_iterations);
    bool fallback = !(ciede2000(fit.lab, lab) <= m_options.fallback_de00);
    constexpr size_t kMaxK = 64;
    size_t idx[kMaxK];
    size_t k = 0;
    // The posterior's spread is the uncertainty where the anchored fit holds; elsewhere the kNN.
    const bool posterior_spread = anchored && !fallback;
    if (fallback || (m_options.uncertainty && !posterior_spread)) {
        Eigen::Vector3f q = feature(rgb);
        float dist_sqr[kMaxK];
        k = index().knn(q.data(), std::min<size_t>(size_t(m_options.k), kMaxK), idx, dist_sqr);
    }
    if (fallback) {
        // The grid start did not reach the colour: start from the best table node
        // (its own eumelanin ratio, oxygenation and thickness), all six free from the start.
        // Same cost function as the first fit, so the lower cost is the better solution.
        FitPrior p = prior;
        p.staged = false;
        FitResult f2 = refine_fit(*m_forward, lab, select_start(rgb, lab, idx, k, p), p, m_options.max_iterations);
        if (f2.cost < fit.cost) fit = f2;
    }
    InverseResult r = finish(rgb, lab, fit, true);
    if (m_options.uncertainty) {
        if (posterior_spread) {
            // Natural units: half the width of the warped mean +- sd interval.
            for (int d = 0; d < kParamCount; ++d) {
                Warp w = m_forward->table().grid.axes[d].warp;
                double lo = std::max(x0[d] - sd[d], m_forward->u_min(d)), hi = std::min(x0[d] + sd[d], m_forward->u_max(d));
                r.uncertainty[size_t(d)] = 0.5 * std::abs(warp_inverse(w, hi) - warp_inverse(w, lo));
            }
            r.occlusion_uncertainty = 0.5 * (std::exp(std::min(x0[kParamCount] + sd[kParamCount], 0.0)) -
                                             std::exp(x0[kParamCount] - sd[kParamCount]));
        } else {
            add_uncertainty(xyz, lab, idx, k, r);
        }
    }
    return r;
}

void InverseMap::invert_batch(const float* rgb, size_t n, InverseResult* out) const {
    if (n > 0) warm_up();  // before the parallel loops (see index())
    // A texture has far fewer distinct colours than pixels: invert each distinct colour (exact
    // float bits) once and copy. The serial hash pass costs ~0.1 us a pixel (1M pixels of 2000
    // colours: 5.4M pixels/s all told, inverse_closure_tool), against ~30 us an inversion.
    if (n >= (size_t(1) << 32)) {  // beyond 32-bit pixel indices: no dedup
#pragma omp parallel for schedule(dynamic, 256)
        for (long long i = 0; i < (long long)n; ++i)
            out[i] = invert(Eigen::Vector3d(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]));
        return;
    }
    std::vector<uint32_t> first(n);  // index of the first pixel of the same colour
    std::vector<uint32_t> unique;
    {
        std::unordered_map<ColorKey, uint32_t, ColorKeyHash> seen;
        seen.reserve(std::min<size_t>(n, 1 << 20));
        for (size_t i = 0; i < n; ++i) {
            auto [it, inserted] = seen.emplace(ColorKey::of(rgb + 3 * i), uint32_t(i));
            if (inserted) unique.push_back(uint32_t(i));
            first[i] = it->second;
        }
    }
#pragma omp parallel for schedule(dynamic, 64)
    for (long j = 0; j < long(unique.size()); ++j) {
        size_t i = unique[size_t(j)];
        out[i] = invert(Eigen::Vector3d(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]));
    }
#pragma omp parallel for schedule(static)
    for (long i = 0; i < long(n); ++i)
        if (first[size_t(i)] != uint32_t(i)) out[i] = out[first[size_t(i)]];
}

}  // namespace skinspace
