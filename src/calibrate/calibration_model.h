#pragma once
// The model that `skinspace calibrate` fits: the two-layer skin model of MODEL.md with five of
// its global constants free, evaluated at a set of fit wavelengths through ReflectanceLut.
//
// Free constants (why these, see config/CALIBRATION.md):
//   baseline_700nm_per_cm  baseline absorption of melanin- and blood-free tissue at 700 nm; with
//   baseline_exponent      its power law, baseline(l) = b700 (l / 700)^exponent. The NIR level
//                          (issue 14: 18-22 % too bright at 850-950 nm) is set by the baseline,
//                          water and scattering there; the visible by melanin and blood, which
//                          each spectrum keeps free.
//   water_volume_fraction  both layers (MODEL.md).
//   scattering_reduced_500nm_per_cm, mie_exponent: mu_s'(l) = a' (0.48 (l/500)^-4 + 0.52
//                          (l/500)^mie); g unchanged, so it is a length rescale of the walks
//                          (reflectance_lut.h).
//   eumelanin_exponent     the power of eumelanin's absorption spectrum, its value at 500 nm kept
//                          (the magnitude is degenerate with each spectrum's melanin fraction):
//                          spectral fits of the paper's model put measured skin at
//                          eumelanin_ratio 0.001, i.e. they want a steeper melanin spectrum.
// Fixed: melanin and haemoglobin spectra (chromophores each spectrum carries), carotene and
// bilirubin (their bands are below 500 nm and weak at the model's concentrations), g, n.
// Each constant's bounds and their literature source are in kConstantSpecs (and in the TOML).
//
// Per spectrum: melanin, eumelanin_ratio, blood, oxygenation, thickness_um (the model's ranges)
// and occlusion o in [kOcclusionMin, 1]; R_model = o * R(params, constants).
// Thread-safety: immutable after construction; const methods are safe concurrently.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "calibrate/reflectance_lut.h"
#include "physics/skin_optics.h"

namespace skinspace {

constexpr int kConstantCount = 6;
enum ConstantIndex {
    kBaseline700 = 0,
    kBaselineExponent,
    kWaterFraction,
    kScatteringA500,
    kMieExponent,
    kEumelaninExponent
};

struct ConstantSpec {
    const char* name;
    const char* unit;
    double min, max;
    const char* bound_source;
};
extern const std::array<ConstantSpec, kConstantCount> kConstantSpecs;

using Constants = std::array<double, kConstantCount>;

// The constants of a model config (baseline at 700 nm from its power law, etc.).
Constants constants_of(const ModelConfig& c);
// The config with `k` written into it (baseline coefficient = b700 / 700^exponent, ...).
ModelConfig with_constants(ModelConfig c, const Constants& k);

constexpr int kSpectrumParams = 6;  // melanin, eumelanin_ratio, blood, oxygenation, thickness_um, occlusion
constexpr double kOcclusionMin = 0.2;
using SpectrumParams = std::array<double, kSpectrumParams>;

class CalibrationModel {
public:
    // Builds one ReflectanceLut per wavelength (the expensive part: white walks), for the
    // scattering of `base`, roulette bound = the least absorption any constants inside the
    // bounds give. Throws what SkinOptics / trace_white throw.
    CalibrationModel(const ModelConfig& base, std::vector<double> fit_wavelengths_nm, const LutOptions& lut = {});

    const std::vector<double>& wavelengths_nm() const { return m_wl; }
    const ModelConfig& base() const { return m_base; }
    // o * R at every fit wavelength.
    void spectrum(const SpectrumParams& p, const Constants& k, double* out) const;
    std::vector<double> spectrum(const SpectrumParams& p, const Constants& k) const;
    uint64_t scatter_events() const;

private:
    ModelConfig m_base;
    std::vector<double> m_wl;
    // Per wavelength: chromophore absorptions [cm^-1] and the base model's mu_s'.
    double m_eu_exponent = 0;  // of the base config
    std::vector<double> m_eu, m_pheo, m_hb, m_hbo2, m_bili, m_car_e, m_car_d, m_water_pure, m_mus_r_base;
    std::vector<std::unique_ptr<ReflectanceLut>> m_lut;
};

// mu_s' of constants k at l (the model's Rayleigh share and exponent, the reference 500 nm).
double reduced_scattering_per_cm(const ModelConfig& base, const Constants& k, double l_nm);

}  // namespace skinspace
