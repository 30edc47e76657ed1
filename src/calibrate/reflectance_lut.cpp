#include "calibrate/reflectance_lut.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Core>
#include "mc/white.h"

namespace skinspace {
namespace {

const double kLnMin = std::log(kAbsorptionMinPerCm);
const double kLnStep = (std::log(kAbsorptionMaxPerCm) - std::log(kAbsorptionMinPerCm)) / (kAbsorptionNodes - 1);

}  // namespace

ReflectanceLut::ReflectanceLut(const SkinOptics& optics, double wavelength_nm, double mu_a_floor_per_cm,
                               size_t index, const LutOptions& o)
    : m_wavelength_nm(wavelength_nm), m_sqrt_t_step(std::sqrt(o.max_thickness_um) / (o.thickness_nodes - 1)) {
    optics.check_wavelength(wavelength_nm);
    mc::Medium medium;
    medium.mu_s_per_cm = optics.mu_s_per_cm(wavelength_nm);
    medium.g = optics.g(wavelength_nm);
    medium.n_inside = optics.config().refractive_index;
    medium.boundary =
        optics.config().exit == ExitBoundary::Fresnel ? mc::Boundary::Fresnel : mc::Boundary::IndexMatched;
    m_t_nodes = o.thickness_nodes;
    std::vector<double> t_cm(static_cast<size_t>(m_t_nodes));
    for (int k = 0; k < m_t_nodes; ++k) t_cm[size_t(k)] = std::pow(k * m_sqrt_t_step, 2) * 1e-4;
    const mc::WhiteWalks w = mc::trace_white(medium, t_cm, o.roulette_share * mu_a_floor_per_cm, o.walks, o.seed,
                                             uint64_t(index));
    m_events = w.scatter_events;
    std::vector<double> mu(kAbsorptionNodes);
    for (int i = 0; i < kAbsorptionNodes; ++i) mu[size_t(i)] = std::exp(kLnMin + i * kLnStep);
    // Exact per-walk sums, factorised: R(a_i, b_j) = sum_w w e^{-a_i Le_w} e^{-b_j Ld_w} / N
    // = (E^T D)_ij / N with E(w, i) = w e^{-a_i Le_w}, D(w, j) = e^{-b_j Ld_w}: one matrix product
    // per thickness, no binning error (cheaper than bake/path_reweight's binned expansion at
    // the few thousand walks a calibration uses).
    const size_t A = size_t(kAbsorptionNodes), N = w.reflected_count(), K = w.thickness_count();
    m_ln_r.resize(size_t(m_t_nodes) * A * A);
    Eigen::MatrixXd E(static_cast<Eigen::Index>(N), static_cast<Eigen::Index>(A)), D(E.rows(), E.cols());
    for (int k = 0; k < m_t_nodes; ++k) {
        for (size_t n = 0; n < N; ++n) {
            const double le = w.path_epi_cm[n * K + size_t(k)];
            const double ld = std::max(0.0, double(w.path_total_cm[n]) - le);
            for (size_t i = 0; i < A; ++i) {
                E(Eigen::Index(n), Eigen::Index(i)) = w.weight[n] * std::exp(-mu[i] * le);
                D(Eigen::Index(n), Eigen::Index(i)) = std::exp(-mu[i] * ld);
            }
        }
        const Eigen::MatrixXd R = E.transpose() * D / double(w.walks_launched);
        for (size_t i = 0; i < A; ++i)
            for (size_t j = 0; j < A; ++j)
                m_ln_r[(size_t(k) * A + i) * A + j] = float(std::log(std::max(R(Eigen::Index(i), Eigen::Index(j)), 1e-12)));
    }
}

double ReflectanceLut::read(double a, double b, double t_um, double k) const {
    const size_t A = size_t(kAbsorptionNodes);
    auto coord = [](double v, int n, int& i0) {
        double x = std::clamp(v, 0.0, double(n - 1));
        i0 = std::min(int(x), n - 2);
        return x - i0;
    };
    int ia, ib, it;
    const double fa = coord((std::log(std::max(a / k, 1e-300)) - kLnMin) / kLnStep, kAbsorptionNodes, ia);
    const double fb = coord((std::log(std::max(b / k, 1e-300)) - kLnMin) / kLnStep, kAbsorptionNodes, ib);
    const double ft = coord(std::sqrt(std::max(t_um * k, 0.0)) / m_sqrt_t_step, m_t_nodes, it);
    double v = 0;
    for (int dt = 0; dt < 2; ++dt)
        for (int da = 0; da < 2; ++da)
            for (int db = 0; db < 2; ++db) {
                const double w = (dt ? ft : 1 - ft) * (da ? fa : 1 - fa) * (db ? fb : 1 - fb);
                v += w * m_ln_r[(size_t(it + dt) * A + size_t(ia + da)) * A + size_t(ib + db)];
            }
    return std::exp(v);
}

}  // namespace skinspace
