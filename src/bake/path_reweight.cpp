#include "bake/path_reweight.h"

#include <cmath>

namespace skinspace {
namespace {

const double kLogRatio = std::log(kBinRatio);

int bin_of(double L) {
    if (!(L >= kBinFirstEdgeCm)) return 0;
    return 1 + int(std::floor(std::log(L / kBinFirstEdgeCm) / kLogRatio));
}

// Bin centre: 0 for bin 0 (paths < 0.1 um, also L_d = 0 exactly), else the geometric middle.
double centre_of(int b) {
    if (b == 0) return 0.0;
    return kBinFirstEdgeCm * std::exp((double(b) - 0.5) * kLogRatio);
}

struct Moments {
    int bins = 0;
    // m[p][q] for the 6 (p, q) with p + q <= 2, each bins x bins (row: epidermal bin).
    Eigen::MatrixXd m00, m10, m01, m20, m11, m02;
    void init(int b) {  // every entry is written afterwards: no zeroing
        bins = b;
        for (auto* m : {&m00, &m10, &m01, &m20, &m11, &m02}) m->resize(b, b);
    }
};

// E_p(i, bin) = a_i^p e^{-a_i c_bin} (scaled by `scale` on a, for the doubled second moment).
Eigen::MatrixXd exp_matrix(const std::vector<double>& mu, const std::vector<double>& centre, int p,
                           double scale) {
    Eigen::MatrixXd E(mu.size(), centre.size());
    for (size_t i = 0; i < mu.size(); ++i) {
        double a = scale * mu[i];
        double ap = p == 0 ? 1.0 : (p == 1 ? a : a * a);
        for (size_t b = 0; b < centre.size(); ++b) E(Eigen::Index(i), Eigen::Index(b)) = ap * std::exp(-a * centre[b]);
    }
    return E;
}

Eigen::MatrixXd combine(const Moments& M, const std::vector<double>& mu_e, const std::vector<double>& mu_d,
                        const std::vector<double>& centre, double scale) {
    Eigen::MatrixXd E0 = exp_matrix(mu_e, centre, 0, scale), E1 = exp_matrix(mu_e, centre, 1, scale),
                    E2 = exp_matrix(mu_e, centre, 2, scale);
    Eigen::MatrixXd D0 = exp_matrix(mu_d, centre, 0, scale), D1 = exp_matrix(mu_d, centre, 1, scale),
                    D2 = exp_matrix(mu_d, centre, 2, scale);
    // Group by the epidermal power to keep three (n_e x B)(B x n_d) products.
    Eigen::MatrixXd T0 = M.m00 * D0.transpose() - M.m01 * D1.transpose() + 0.5 * (M.m02 * D2.transpose());
    Eigen::MatrixXd T1 = M.m10 * D0.transpose() - M.m11 * D1.transpose();
    Eigen::MatrixXd T2 = M.m20 * D0.transpose();
    return E0 * T0 - E1 * T1 + 0.5 * (E2 * T2);
}

}  // namespace

ReweightResult reweight_grid(const ExitedWalks& w, const std::vector<double>& mu_e,
                             const std::vector<double>& mu_d) {
    int max_bin = 0;
    for (size_t i = 0; i < w.count; ++i) max_bin = std::max(max_bin, bin_of(w.path_total_cm[i]));
    int bins = max_bin + 1;
    std::vector<double> centre(static_cast<size_t>(bins));
    for (int b = 0; b < bins; ++b) centre[size_t(b)] = centre_of(b);

    // Accumulate the 12 sums of a bin side by side (w and w^2 times 1, de, dd, de^2, de dd,
    // dd^2): one walk touches one 96-byte record instead of 12 matrices of bins^2 doubles each
    // (the scattered updates were cache misses), then unpack to the matrices.
    constexpr int kSums = 12;
    // Per-thread buffers reused across calls (one call per thickness and wavelength): fresh
    // multi-megabyte allocations cost a page fault per 4 KiB each time.
    thread_local std::vector<double> acc;
    acc.assign(size_t(bins) * size_t(bins) * kSums, 0.0);
    for (size_t i = 0; i < w.count; ++i) {
        double wt = w.weight[i];
        double le = w.path_epi_cm[i * w.stride];
        double ld = std::max(0.0, double(w.path_total_cm[i]) - le);
        int be = bin_of(le), bd = bin_of(ld);
        double de = le - centre[size_t(be)], dd = ld - centre[size_t(bd)];
        double* a = acc.data() + (size_t(be) * size_t(bins) + size_t(bd)) * kSums;
        const double w2 = wt * wt;
        const double terms[6] = {1.0, de, dd, de * de, de * dd, dd * dd};
        for (int j = 0; j < 6; ++j) {
            a[j] += wt * terms[j];
            a[6 + j] += w2 * terms[j];
        }
    }
    thread_local Moments m1, m2;  // weight and weight^2 moments
    m1.init(bins);
    m2.init(bins);
    for (int be = 0; be < bins; ++be)
        for (int bd = 0; bd < bins; ++bd) {
            const double* a = acc.data() + (size_t(be) * size_t(bins) + size_t(bd)) * kSums;
            Moments* ms[2] = {&m1, &m2};
            for (int h = 0; h < 2; ++h) {
                Moments& m = *ms[h];
                const double* b = a + 6 * h;
                m.m00(be, bd) = b[0];
                m.m10(be, bd) = b[1];
                m.m01(be, bd) = b[2];
                m.m20(be, bd) = b[3];
                m.m11(be, bd) = b[4];
                m.m02(be, bd) = b[5];
            }
        }
    // Second moment: (w e^{-aL})^2 = w^2 e^{-2aL}: the same expansion with doubled absorption
    // around the same centres, so its moments use de, dd with the factor 2 in a.
    ReweightResult r;
    double n = double(w.launched);
    Eigen::MatrixXd s1 = combine(m1, mu_e, mu_d, centre, 1.0);
    Eigen::MatrixXd s2 = combine(m2, mu_e, mu_d, centre, 2.0);
    r.reflectance = s1 / n;
    Eigen::MatrixXd var = (s2 / n - r.reflectance.cwiseProduct(r.reflectance)).cwiseMax(0.0) / std::max(1.0, n - 1);
    r.stderr_ = var.cwiseSqrt();
    return r;
}

double reweight_exact(const ExitedWalks& w, double a, double b) {
    double s = 0;
    for (size_t i = 0; i < w.count; ++i) {
        double le = w.path_epi_cm[i * w.stride];
        double ld = std::max(0.0, double(w.path_total_cm[i]) - le);
        s += double(w.weight[i]) * std::exp(-a * le - b * ld);
    }
    return s / double(w.launched);
}

}  // namespace skinspace
