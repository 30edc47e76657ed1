#include "calibrate/calibration_model.h"

#include <algorithm>
#include <cmath>

namespace skinspace {

const std::array<ConstantSpec, kConstantCount> kConstantSpecs = {{
    {"baseline_700nm_per_cm", "cm^-1", 0.1, 1.5,
     "Saidi 1992 power law gives 0.43 at 700 nm, Jacques 1998 (OMLC skin optics summary, 0.244 + 85.3 "
     "exp(-(l-154)/66.2)) 0.27; bounds x0.25-x3.5 of Saidi for inter-subject variation"},
    {"baseline_exponent", "1", -4.5, -0.5,
     "Saidi 1992: -3.255; Jacques 1998's baseline has a local exponent of -0.9 at 700 nm and flattens "
     "above; bounds span both and beyond"},
    {"water_volume_fraction", "1", 0.4, 0.8,
     "dermis water 0.6-0.7 by volume (Jacques 2013, Phys. Med. Biol. 58:R37, doi:10.1088/0031-9155/58/"
     "11/R37), epidermis lower; one fraction for both layers as in MODEL.md"},
    {"scattering_reduced_500nm_per_cm", "cm^-1", 18.0, 70.0,
     "Jacques 2013 (Phys. Med. Biol. 58:R37) table of mu_s'(500 nm): skin 46.0, dermis 43.6, epidermis "
     "66.7 cm^-1; paper 36.4; lower bound half the paper's"},
    {"mie_exponent", "1", -1.5, 0.0,
     "Jacques 2013: Mie power b_Mie 0.56 (skin, dermis), 0.69 (epidermis), 0.3-1.5 across soft tissue; "
     "paper 0.22"},
    {"eumelanin_exponent", "1", -5.0, -2.5,
     "Jacques 1998 (OMLC melanin summary): eumelanin -3.33, pheomelanin -4.75; bounds span both and "
     "flatter; value at 500 nm kept"},
}};

Constants constants_of(const ModelConfig& c) {
    return {c.baseline.coefficient_per_cm * std::pow(700.0, c.baseline.exponent), c.baseline.exponent,
            c.water_volume_fraction, c.mu_s_reduced_ref_per_cm, c.mie_exponent, c.eumelanin.exponent};
}

ModelConfig with_constants(ModelConfig c, const Constants& k) {
    c.baseline.exponent = k[kBaselineExponent];
    c.baseline.coefficient_per_cm = k[kBaseline700] / std::pow(700.0, k[kBaselineExponent]);
    c.water_volume_fraction = k[kWaterFraction];
    c.mu_s_reduced_ref_per_cm = k[kScatteringA500];
    c.mie_exponent = k[kMieExponent];
    // Same absorption at 500 nm, new power.
    c.eumelanin.coefficient_per_cm *= std::pow(500.0, c.eumelanin.exponent - k[kEumelaninExponent]);
    c.eumelanin.exponent = k[kEumelaninExponent];
    return c;
}

double reduced_scattering_per_cm(const ModelConfig& c, const Constants& k, double l) {
    const double x = l / c.scattering_ref_nm;
    return k[kScatteringA500] *
           (c.rayleigh_share * std::pow(x, c.rayleigh_exponent) + c.mie_share * std::pow(x, k[kMieExponent]));
}

CalibrationModel::CalibrationModel(const ModelConfig& base, std::vector<double> wl, const LutOptions& lut)
    : m_base(base), m_wl(std::move(wl)), m_eu_exponent(base.eumelanin.exponent) {
    ModelConfig water_cfg = base;
    water_cfg.water_enabled = true;
    water_cfg.water_volume_fraction = 1.0;
    const SkinOptics optics(base), water(water_cfg);
    const size_t W = m_wl.size();
    m_lut.resize(W);
    m_eu.resize(W), m_pheo.resize(W), m_hb.resize(W), m_hbo2.resize(W), m_bili.resize(W), m_car_e.resize(W),
        m_car_d.resize(W), m_water_pure.resize(W), m_mus_r_base.resize(W);
    for (size_t i = 0; i < W; ++i) optics.check_wavelength(m_wl[i]);
    // One wavelength per thread (trace_white inside runs on one thread then; its results do not
    // depend on the thread count, so neither do these).
#pragma omp parallel for schedule(dynamic, 1)
    for (long long ii = 0; ii < (long long)W; ++ii) {
        const size_t i = size_t(ii);
        const double l = m_wl[i];
        m_eu[i] = optics.eumelanin_per_cm(l);
        m_pheo[i] = optics.pheomelanin_per_cm(l);
        m_hb[i] = optics.deoxyhemoglobin_per_cm(l);
        m_hbo2[i] = optics.oxyhemoglobin_per_cm(l);
        m_bili[i] = optics.bilirubin_per_cm(l);
        m_car_e[i] = optics.carotene_epidermis_per_cm(l);
        m_car_d[i] = optics.carotene_dermis_per_cm(l);
        m_water_pure[i] = water.water_per_cm(l);
        m_mus_r_base[i] = optics.mu_s_reduced_per_cm(l);
        // Least absorption inside the bounds (baseline and water at their least, no chromophore
        // beyond the 0.001 minimum of the ranges ignored), read at a / k with k at its largest.
        double base_min = INFINITY, k_max = 0;
        for (double b700 : {kConstantSpecs[kBaseline700].min})
            for (double e : {kConstantSpecs[kBaselineExponent].min, kConstantSpecs[kBaselineExponent].max})
                base_min = std::min(base_min, b700 * std::pow(l / 700.0, e));
        for (double e : {kConstantSpecs[kMieExponent].min, kConstantSpecs[kMieExponent].max}) {
            Constants k = constants_of(base);
            k[kScatteringA500] = kConstantSpecs[kScatteringA500].max;
            k[kMieExponent] = e;
            k_max = std::max(k_max, reduced_scattering_per_cm(base, k, l) / m_mus_r_base[i]);
        }
        const double floor = (base_min + kConstantSpecs[kWaterFraction].min * m_water_pure[i]) / k_max;
        m_lut[i] = std::make_unique<ReflectanceLut>(optics, l, std::max(floor, kAbsorptionMinPerCm), i, lut);
    }
}

void CalibrationModel::spectrum(const SpectrumParams& p, const Constants& k, double* out) const {
    const double vm = p[0], phi = p[1], vb = p[2], s = p[3], t = p[4], o = p[5];
    for (size_t i = 0; i < m_wl.size(); ++i) {
        const double l = m_wl[i];
        const double base = k[kBaseline700] * std::pow(l / 700.0, k[kBaselineExponent]);
        const double water = k[kWaterFraction] * m_water_pure[i];
        const double eu = m_eu[i] * std::pow(l / 500.0, k[kEumelaninExponent] - m_eu_exponent);
        const double epi = vm * (phi * eu + (1 - phi) * m_pheo[i]) + (1 - vm) * (m_car_e[i] + base) + water;
        const double derm = vb * ((1 - s) * m_hb[i] + s * m_hbo2[i] + m_bili[i] + m_car_d[i]) + (1 - vb) * base + water;
        const double scale = reduced_scattering_per_cm(m_base, k, l) / m_mus_r_base[i];
        out[i] = o * m_lut[i]->read(epi, derm, t, scale);
    }
}

std::vector<double> CalibrationModel::spectrum(const SpectrumParams& p, const Constants& k) const {
    std::vector<double> r(m_wl.size());
    spectrum(p, k, r.data());
    return r;
}

uint64_t CalibrationModel::scatter_events() const {
    uint64_t e = 0;
    for (const auto& l : m_lut) e += l->scatter_events();
    return e;
}

}  // namespace skinspace
