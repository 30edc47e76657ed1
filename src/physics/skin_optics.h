#pragma once
// Absorption and scattering of the two-layer skin model (MODEL.md), per wavelength.
//
// All coefficients are natural-log (base e) in cm^-1; wavelengths in nm. Tabulated chromophores
// (haemoglobin, bilirubin, carotene, water) are linearly interpolated; beyond a table's last
// sample they are 0 (MODEL.md: bilirubin and carotene "0 above 700 nm"); water is 0 when the
// config disables it. Wavelengths outside the water and haemoglobin tables (below 250 nm or
// above 1009 nm) are not meaningful: `check_wavelength` throws for them.
//
// Construction reads the tables (throws std::runtime_error naming the file on any problem).
// Afterwards the object is immutable: every method is const and safe for concurrent callers.
#include "config/model_config.h"
#include "core/tabulated.h"
#include "physics/skin_params.h"

namespace skinspace {

class SkinOptics {
public:
    explicit SkinOptics(ModelConfig config);

    const ModelConfig& config() const { return m_config; }

    // Chromophores, each as mu_a of the pure substance at the model's concentration [cm^-1].
    double eumelanin_per_cm(double wavelength_nm) const;
    double pheomelanin_per_cm(double wavelength_nm) const;
    double baseline_per_cm(double wavelength_nm) const;
    double oxyhemoglobin_per_cm(double wavelength_nm) const;    // whole blood, 150 g/L
    double deoxyhemoglobin_per_cm(double wavelength_nm) const;  // whole blood, 150 g/L
    double bilirubin_per_cm(double wavelength_nm) const;        // in blood, 0.05 g/L
    double carotene_epidermis_per_cm(double wavelength_nm) const;
    double carotene_dermis_per_cm(double wavelength_nm) const;
    double water_per_cm(double wavelength_nm) const;  // volume_fraction * pure water; 0 if off

    // Layer totals (MODEL.md "Layer totals").
    double mu_a_epidermis_per_cm(const SkinParams& p, double wavelength_nm) const;
    double mu_a_dermis_per_cm(const SkinParams& p, double wavelength_nm) const;
    // Layer totals written through the two parameters that each depends on (used by the bake).
    double mu_a_epidermis_per_cm(double melanin, double eumelanin_ratio, double wavelength_nm) const;
    double mu_a_dermis_per_cm(double blood, double oxygenation, double wavelength_nm) const;

    // Scattering, identical in both layers.
    double mu_s_reduced_per_cm(double wavelength_nm) const;
    double g(double wavelength_nm) const;  // Henyey-Greenstein anisotropy
    double mu_s_per_cm(double wavelength_nm) const { return mu_s_reduced_per_cm(wavelength_nm) / (1 - g(wavelength_nm)); }

    // Throws std::invalid_argument when a wavelength is outside what the tables support
    // (the model needs haemoglobin and water there): the message gives the valid range.
    void check_wavelength(double wavelength_nm) const;
    double min_wavelength_nm() const;
    double max_wavelength_nm() const;

    // Throws std::invalid_argument when a parameter lies outside the model's ranges.
    void check_params(const SkinParams& p) const;

private:
    ModelConfig m_config;
    Tabulated m_hbo2, m_hb, m_bilirubin, m_carotene, m_water;  // eps (cm^-1/M) or mu_a
};

// The shipped model (config/model.toml), or the one at `path`.
SkinOptics load_skin_optics(const std::string& path = "");

}  // namespace skinspace
