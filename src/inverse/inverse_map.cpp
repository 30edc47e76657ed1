#include "inverse/inverse_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/srgb.h"

namespace skinspace {

namespace {
// Floor of a channel before ln() in the log-RGB feature: 1e-6 is 120 dB below white, far
// darker than any table colour, so it only keeps zero / negative inputs finite.
constexpr double kLogFloor = 1e-6;
// Inverse-distance weights 1 / (d^2 + eps): eps keeps an exact hit finite (feature units^2).
constexpr double kIdwEps = 1e-8;
}  // namespace

KnnSpace parse_knn_space(const std::string& n) {
    if (n == "linear_rgb") return KnnSpace::linear_rgb;
    if (n == "log_rgb") return KnnSpace::log_rgb;
    if (n == "lab") return KnnSpace::lab;
    throw std::invalid_argument("kNN space '" + n + "' is not one of: linear_rgb, log_rgb, lab");
}

const char* knn_space_name(KnnSpace s) {
    switch (s) {
        case KnnSpace::linear_rgb: return "linear_rgb";
        case KnnSpace::log_rgb: return "log_rgb";
        case KnnSpace::lab: return "lab";
    }
    return "?";
}

Eigen::Vector3f InverseMap::feature(const Eigen::Vector3d& rgb) const {
    switch (m_options.knn_space) {
        case KnnSpace::linear_rgb: return rgb.cast<float>();
        case KnnSpace::log_rgb: return rgb.cwiseMax(kLogFloor).array().log().matrix().cast<float>();
        case KnnSpace::lab: return xyz_to_lab(linear_srgb_to_xyz(rgb), m_forward->white_xyz()).cast<float>();
    }
    return rgb.cast<float>();
}

InverseMap::InverseMap(std::shared_ptr<const ForwardMap> forward, InverseOptions options)
    : m_forward(std::move(forward)), m_options(std::move(options)) {
    if (!m_forward) throw std::invalid_argument("InverseMap: null forward map");
    if (m_options.k < 1) throw std::invalid_argument("InverseMap: k = " + std::to_string(m_options.k) + ", must be >= 1");
    if (m_options.occlusion_levels.empty()) throw std::invalid_argument("InverseMap: no occlusion levels");
    for (double o : m_options.occlusion_levels)
        if (!(o > 0 && o <= 1))
            throw std::invalid_argument("InverseMap: occlusion level " + std::to_string(o) + " outside (0, 1]");
    if (!m_options.prior.fit_occlusion) m_options.occlusion_levels = {1.0};
    const SkinTable& t = m_forward->table();
    size_t n = t.nodes(), L = m_options.occlusion_levels.size();
    m_node_u.resize(n);
    for (size_t node = 0; node < n; ++node) {
        size_t rest = node;
        for (int d = kParamCount - 1; d >= 0; --d) {
            int nd = t.grid.axes[d].nodes;
            size_t i = rest % size_t(nd);
            rest /= size_t(nd);
            m_node_u[node][d] = m_forward->u_min(d) + (m_forward->u_max(d) - m_forward->u_min(d)) * double(i) / (nd - 1);
        }
    }
    std::vector<float> pts(3 * n * L);
    for (size_t node = 0; node < n; ++node) {
        Eigen::Vector3d rgb(t.rgb_linear[3 * node], t.rgb_linear[3 * node + 1], t.rgb_linear[3 * node + 2]);
        for (size_t j = 0; j < L; ++j) {
            Eigen::Vector3f f = feature(m_options.occlusion_levels[j] * rgb);
            for (int c = 0; c < 3; ++c) pts[3 * (node * L + j) + c] = f[c];
        }
    }
    m_index = std::make_unique<KnnIndex>(std::move(pts));
}

InverseResult InverseMap::finish(const Eigen::Vector3d& rgb, const Eigen::Vector3d& lab_target,
                                 const FitResult& fit, bool valid) const {
    InverseResult r;
    WarpedParams u;
    for (int d = 0; d < kParamCount; ++d) u[d] = fit.x[d];
    r.params = m_forward->from_warped(u);
    r.occlusion = std::exp(fit.x[kParamCount]);
    r.residual_de00 = ciede2000(fit.lab, lab_target);
    if (!std::isfinite(r.residual_de00)) r.residual_de00 = kInvalidResidual;
    bool positive = rgb.minCoeff() > 0;
    r.in_gamut = valid && positive && r.residual_de00 < m_options.in_gamut_de00;
    return r;
}

InverseResult InverseMap::invert_from(const Eigen::Vector3d& rgb, const FitVector& x0) const {
    Eigen::Vector3d lab = xyz_to_lab(linear_srgb_to_xyz(rgb), m_forward->white_xyz());
    FitResult fit = refine_fit(*m_forward, lab, x0, m_options.prior, m_options.max_iterations);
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
        SkinParams p = m_forward->from_warped(m_node_u[node]);
        auto a = params_to_array(p);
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
    Eigen::Vector3f q = feature(rgb);
    constexpr size_t kMaxK = 64;
    size_t idx[kMaxK];
    float dist_sqr[kMaxK];
    size_t k = m_index->knn(q.data(), std::min<size_t>(size_t(m_options.k), kMaxK), idx, dist_sqr);
    FitVector x0 = FitVector::Zero();
    double wsum = 0;
    for (size_t i = 0; i < k; ++i) {
        double w = 1.0 / (double(dist_sqr[i]) + kIdwEps);
        const WarpedParams& u = m_node_u[node_of(idx[i])];
        for (int d = 0; d < kParamCount; ++d) x0[d] += w * u[d];
        x0[kParamCount] += w * std::log(occlusion_of(idx[i]));
        wsum += w;
    }
    x0 /= wsum;
    FitResult fit = refine_fit(*m_forward, lab, x0, m_options.prior, m_options.max_iterations);
    InverseResult r = finish(rgb, lab, fit, true);
    if (m_options.uncertainty) add_uncertainty(xyz, lab, idx, k, r);
    return r;
}

void InverseMap::invert_batch(const float* rgb, size_t n, InverseResult* out) const {
#pragma omp parallel for schedule(dynamic, 256)
    for (long i = 0; i < long(n); ++i)
        out[i] = invert(Eigen::Vector3d(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]));
}

}  // namespace skinspace
