#pragma once
// The skin model's constants (../shared/MODEL.md), as read from config/model.toml.
// Units are in the member names; wavelengths in nm, absorption and scattering in cm^-1.
// A plain value type: copy freely, share read-only across threads.
#include <optional>
#include <string>

#include "config/skin_prior.h"

namespace skinspace {

enum class ExitBoundary { IndexMatched, Fresnel };

struct PowerLaw {            // mu_a = coefficient_per_cm * lambda_nm^exponent
    double coefficient_per_cm = 0;
    double exponent = 0;
};

struct ParameterRange {
    double min = 0, max = 0;
};

struct ModelConfig {
    PowerLaw eumelanin{6.6e11, -3.33};
    PowerLaw pheomelanin{2.9e15, -4.75};
    PowerLaw baseline{7.84e8, -3.255};

    std::string hemoglobin_table;  // absolute path; columns eps_HbO2, eps_Hb (cm^-1/M)
    double hemoglobin_g_per_l = 150, hemoglobin_g_per_mol = 64500;
    std::string bilirubin_table;   // column eps_bilirubin
    double bilirubin_g_per_l = 0.05, bilirubin_g_per_mol = 585;
    std::string carotene_table;    // column eps_betacarotene
    double carotene_epi_g_per_l = 2.1e-4, carotene_derm_g_per_l = 7.0e-5,
           carotene_g_per_mol = 537;

    bool water_enabled = true;
    std::string water_table;       // column mua_water (cm^-1)
    double water_volume_fraction = 0.7;

    double mu_s_reduced_ref_per_cm = 36.4, scattering_ref_nm = 500;
    double rayleigh_share = 0.48, rayleigh_exponent = -4.0;
    double mie_share = 0.52, mie_exponent = -0.22;
    double g_intercept = 0.62, g_slope_per_nm = 0.29e-3;

    double refractive_index = 1.4;
    ExitBoundary exit = ExitBoundary::IndexMatched;

    ParameterRange melanin{0.001, 1}, eumelanin_ratio{0.001, 1}, blood{0.001, 1},
        oxygenation{0.001, 1}, thickness_um{10, 350};

    double spectrum_start_nm = 380, spectrum_stop_nm = 1000, spectrum_step_nm = 2;

    // Where measured skin lies in this model (optional [skin_prior], config/skin_prior.h): the
    // inverse's prior for tables baked from it. The bake does not use it.
    std::optional<SkinPrior> skin_prior;

    std::string source_path;  // the file it came from
    std::string source_text;  // its full text, stored in table provenance
};

// Reads and validates a model TOML (see config/model.toml for every key, unit and source).
// Throws std::runtime_error "FILE:LINE:COL: key 'k': value V outside [a, b]" etc. for unknown
// keys, missing keys, wrong units, out-of-range values, missing table files.
ModelConfig load_model_config(const std::string& path);
ModelConfig parse_model_config(const std::string& text, const std::string& name,
                               const std::string& base_dir);

const char* exit_boundary_name(ExitBoundary b);  // "index_matched" | "fresnel"

}  // namespace skinspace
