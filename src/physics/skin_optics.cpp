#include "physics/skin_optics.h"
#include "core/format.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "core/csv_table.h"
#include "core/paths.h"

namespace skinspace {
namespace {

// ln(10): the tables hold decadic molar extinction; MODEL.md's conventions show the
// released model applies it (dropping it moves the spectra 0.044 RMS away).
constexpr double kLn10 = 2.302585092994046;

Tabulated column(const std::string& path, const std::string& name) {
    CsvTable t = read_csv_table(path);
    return Tabulated(t.x, t.columns[t.column(name)], 0.0);
}

}  // namespace

SkinOptics::SkinOptics(ModelConfig config) : m_config(std::move(config)) {
    m_hbo2 = column(m_config.hemoglobin_table, "eps_HbO2");
    m_hb = column(m_config.hemoglobin_table, "eps_Hb");
    m_bilirubin = column(m_config.bilirubin_table, "eps_bilirubin");
    m_carotene = column(m_config.carotene_table, "eps_betacarotene");
    m_water = column(m_config.water_table, "mua_water");
}

double SkinOptics::eumelanin_per_cm(double l) const {
    return m_config.eumelanin.coefficient_per_cm * std::pow(l, m_config.eumelanin.exponent);
}
double SkinOptics::pheomelanin_per_cm(double l) const {
    return m_config.pheomelanin.coefficient_per_cm * std::pow(l, m_config.pheomelanin.exponent);
}
double SkinOptics::baseline_per_cm(double l) const {
    return m_config.baseline.coefficient_per_cm * std::pow(l, m_config.baseline.exponent);
}
double SkinOptics::oxyhemoglobin_per_cm(double l) const {
    return kLn10 * m_hbo2(l) * m_config.hemoglobin_g_per_l / m_config.hemoglobin_g_per_mol;
}
double SkinOptics::deoxyhemoglobin_per_cm(double l) const {
    return kLn10 * m_hb(l) * m_config.hemoglobin_g_per_l / m_config.hemoglobin_g_per_mol;
}
// The PhotochemCAD tables are noisy past ~520 nm and dip below zero there (SOURCES.md);
// a negative absorption would be unphysical, so it is clipped at 0.
double SkinOptics::bilirubin_per_cm(double l) const {
    return std::max(0.0, kLn10 * m_bilirubin(l) * m_config.bilirubin_g_per_l /
                             m_config.bilirubin_g_per_mol);
}
double SkinOptics::carotene_epidermis_per_cm(double l) const {
    return std::max(0.0, kLn10 * m_carotene(l) * m_config.carotene_epi_g_per_l /
                             m_config.carotene_g_per_mol);
}
double SkinOptics::carotene_dermis_per_cm(double l) const {
    return std::max(0.0, kLn10 * m_carotene(l) * m_config.carotene_derm_g_per_l /
                             m_config.carotene_g_per_mol);
}
double SkinOptics::water_per_cm(double l) const {
    return m_config.water_enabled ? m_config.water_volume_fraction * m_water(l) : 0.0;
}

double SkinOptics::mu_a_epidermis_per_cm(double vm, double phi, double l) const {
    double melanin = phi * eumelanin_per_cm(l) + (1 - phi) * pheomelanin_per_cm(l);
    return vm * melanin + (1 - vm) * (carotene_epidermis_per_cm(l) + baseline_per_cm(l)) +
           water_per_cm(l);
}
double SkinOptics::mu_a_dermis_per_cm(double vb, double s, double l) const {
    double blood = (1 - s) * deoxyhemoglobin_per_cm(l) + s * oxyhemoglobin_per_cm(l) +
                   bilirubin_per_cm(l) + carotene_dermis_per_cm(l);
    return vb * blood + (1 - vb) * baseline_per_cm(l) + water_per_cm(l);
}
double SkinOptics::mu_a_epidermis_per_cm(const SkinParams& p, double l) const {
    return mu_a_epidermis_per_cm(p.melanin, p.eumelanin_ratio, l);
}
double SkinOptics::mu_a_dermis_per_cm(const SkinParams& p, double l) const {
    return mu_a_dermis_per_cm(p.blood, p.oxygenation, l);
}

double SkinOptics::mu_s_reduced_per_cm(double l) const {
    const ModelConfig& c = m_config;
    double x = l / c.scattering_ref_nm;
    return c.mu_s_reduced_ref_per_cm *
           (c.rayleigh_share * std::pow(x, c.rayleigh_exponent) + c.mie_share * std::pow(x, c.mie_exponent));
}
double SkinOptics::g(double l) const { return m_config.g_intercept + m_config.g_slope_per_nm * l; }

double SkinOptics::min_wavelength_nm() const {
    return std::max(m_hbo2.x().front(), m_config.water_enabled ? m_water.x().front() : 0.0);
}
double SkinOptics::max_wavelength_nm() const {
    return std::min(m_hbo2.x().back(), m_config.water_enabled ? m_water.x().back() : 1e9);
}

void SkinOptics::check_wavelength(double l) const {
    double lo = min_wavelength_nm(), hi = max_wavelength_nm();
    if (!(l >= lo && l <= hi))
        throw std::invalid_argument("wavelength " + format_number(l) + " nm is outside the model's data (" +
                                    format_number(lo) + "-" + format_number(hi) +
                                    " nm, limited by the haemoglobin and water tables)");
    double gl = g(l);
    if (!(gl > -1 && gl < 1))
        throw std::invalid_argument("anisotropy g = " + format_number(gl) + " at " + format_number(l) +
                                    " nm is outside (-1, 1); check scattering.g_* in the model config");
}

void SkinOptics::check_params(const SkinParams& p) const {
    auto chk = [](const char* name, double v, const ParameterRange& r) {
        if (!(v >= r.min && v <= r.max))
            throw std::invalid_argument(std::string(name) + " = " + format_number(v) +
                                        " is outside the model range [" + format_number(r.min) + ", " +
                                        format_number(r.max) + "]");
    };
    chk("melanin", p.melanin, m_config.melanin);
    chk("eumelanin_ratio", p.eumelanin_ratio, m_config.eumelanin_ratio);
    chk("blood", p.blood, m_config.blood);
    chk("oxygenation", p.oxygenation, m_config.oxygenation);
    chk("thickness_um", p.thickness_um, m_config.thickness_um);
}

SkinOptics load_skin_optics(const std::string& path) {
    return SkinOptics(load_model_config(path.empty() ? default_model_config() : path));
}

}  // namespace skinspace
