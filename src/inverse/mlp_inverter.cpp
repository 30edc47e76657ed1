// Method mlp: the compact network's encoder (mlp/skin_mlp.h), its residual through the table's
// forward map; with refine = always the table inverse's fit from the encoder's output.
#include <cmath>
#include <vector>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "color/srgb.h"
#include "core/paths.h"
#include "inverse/inverter.h"
#include "inverse/mlp_invert.h"
#include "mlp/skin_mlp.h"

namespace skinspace {

namespace {

class MlpInverter final : public Inverter {
public:
    MlpInverter(const InverterSetup& setup, InverterTables tables)
        : Inverter(setup, std::move(tables)),
          m_mlp(SkinMlp::load(setup.mlp_path.empty() ? mlp_path_for(setup.table_path.empty() ? default_table_path()
                                                                                               : setup.table_path)
                                                     : setup.mlp_path,
                              &forward().table())) {}
    InverseMethod method() const override { return InverseMethod::mlp; }
    bool has_uncertainty() const override { return false; }
    void invert(const float* rgb, size_t n, InverseResult* out, InverterStats* stats) const override {
        if (m_setup.refine == CacheRefine::always)
            mlp_invert_refined(m_mlp, *table_inverse(), rgb, n, out);
        else
            mlp_invert(m_mlp, forward(), rgb, n, out, m_setup.inverse.in_gamut_de00);
        if (stats) stats->colors += n;
    }

private:
    SkinMlp m_mlp;
};

}  // namespace

void mlp_invert(const SkinMlp& mlp, const ForwardMap& f, const float* rgb, size_t n, InverseResult* out,
                double in_gamut_de00) {
    std::vector<SkinParams> p(n);
    std::vector<double> occlusion(n);
    mlp.estimate(rgb, n, p.data(), occlusion.data());
    for (size_t i = 0; i < n; ++i) {
        out[i] = InverseResult{};
        out[i].params = p[i];
        out[i].occlusion = occlusion[i];
    }
    std::vector<ForwardColor> col(n);
    f.colors(p.data(), n, col.data());
#pragma omp parallel for schedule(static)
    for (long li = 0; li < long(n); ++li) {
        const size_t i = size_t(li);
        const float* c = rgb + 3 * i;
        if (!(std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]))) {
            out[i].residual_de00 = kInvalidResidual;
            out[i].in_gamut = false;
            continue;
        }
        const Eigen::Vector3d in(c[0], c[1], c[2]);
        const Eigen::Vector3d lab_in = xyz_to_lab(linear_srgb_to_xyz(in), f.white_xyz());
        const Eigen::Vector3d lab_fit = xyz_to_lab(out[i].occlusion * col[i].xyz, f.white_xyz());
        set_residual(out[i], ciede2000(lab_fit, lab_in), in.minCoeff() > 0, in_gamut_de00);
    }
}

void mlp_invert_refined(const SkinMlp& mlp, const InverseMap& inverse, const float* rgb, size_t n, InverseResult* out) {
    std::vector<float> fit(kFitDims * n);
    std::vector<char> valid(n);
    mlp.encode(rgb, n, fit.data(), reinterpret_cast<bool*>(valid.data()));
#pragma omp parallel for schedule(dynamic, 64)
    for (long li = 0; li < long(n); ++li) {
        const size_t i = size_t(li);
        if (!valid[i]) {  // the prior centre the weights record, o = 1
            out[i] = InverseResult{};
            out[i].params = array_to_params(mlp.invalid_params);
            out[i].residual_de00 = kInvalidResidual;
            out[i].in_gamut = false;
            continue;
        }
        FitVector x0;
        for (int d = 0; d < kFitDims; ++d) x0[d] = double(fit[kFitDims * i + size_t(d)]);
        out[i] = inverse.invert_from(Eigen::Vector3d(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]), x0);
        out[i].uncertainty = {};
        out[i].occlusion_uncertainty = 0;
    }
}

std::unique_ptr<Inverter> make_mlp_inverter(const InverterSetup& setup, InverterTables tables) {
    return std::unique_ptr<Inverter>(new MlpInverter(setup, std::move(tables)));
}

}  // namespace skinspace
