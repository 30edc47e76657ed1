#include "config/model_config.h"
#include "core/input_limits.h"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "config/toml_reader.h"

namespace skinspace {
namespace {

constexpr double kHuge = 1e30;

std::string table_path(TomlReader& r, const std::string& key, const std::string& base_dir) {
    std::string rel = r.string(key);
    std::filesystem::path p(rel);
    if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
    std::error_code ec;
    if (!std::filesystem::exists(std::filesystem::symlink_status(p, ec)))
        r.fail(key, "table file '" + p.string() + "' does not exist");
    return p.string();
}

PowerLaw power_law(TomlReader& r, const std::string& section) {
    PowerLaw p;
    p.coefficient_per_cm = r.quantity(section + ".coefficient", "cm^-1", 0, kHuge).value;
    p.exponent = r.quantity(section + ".exponent", "1", -10, 0).value;
    return p;
}

ModelConfig parse(TomlReader& r, const std::string& base_dir) {
    ModelConfig m;
    m.eumelanin = power_law(r, "eumelanin");
    m.pheomelanin = power_law(r, "pheomelanin");
    m.baseline = power_law(r, "baseline");

    m.hemoglobin_table = table_path(r, "hemoglobin.table", base_dir);
    m.hemoglobin_g_per_l = r.quantity("hemoglobin.concentration", "g/L", 0, 1000).value;
    m.hemoglobin_g_per_mol = r.quantity("hemoglobin.molar_mass", "g/mol", 1, 1e7).value;
    m.bilirubin_table = table_path(r, "bilirubin.table", base_dir);
    m.bilirubin_g_per_l = r.quantity("bilirubin.concentration", "g/L", 0, 1000).value;
    m.bilirubin_g_per_mol = r.quantity("bilirubin.molar_mass", "g/mol", 1, 1e7).value;
    m.carotene_table = table_path(r, "carotene.table", base_dir);
    m.carotene_epi_g_per_l = r.quantity("carotene.concentration_epidermis", "g/L", 0, 1000).value;
    m.carotene_derm_g_per_l = r.quantity("carotene.concentration_dermis", "g/L", 0, 1000).value;
    m.carotene_g_per_mol = r.quantity("carotene.molar_mass", "g/mol", 1, 1e7).value;

    m.water_enabled = r.boolean("water.enabled");
    m.water_table = table_path(r, "water.table", base_dir);
    m.water_volume_fraction = r.quantity("water.volume_fraction", "1", 0, 1).value;

    m.mu_s_reduced_ref_per_cm = r.quantity("scattering.reduced_at_reference", "cm^-1", 0, 1e5).value;
    m.scattering_ref_nm = r.quantity("scattering.reference_wavelength", "nm", 1, 1e5).value;
    m.rayleigh_share = r.quantity("scattering.rayleigh_share", "1", 0, 1).value;
    m.rayleigh_exponent = r.quantity("scattering.rayleigh_exponent", "1", -10, 10).value;
    m.mie_share = r.quantity("scattering.mie_share", "1", 0, 1).value;
    m.mie_exponent = r.quantity("scattering.mie_exponent", "1", -10, 10).value;
    m.g_intercept = r.quantity("scattering.g_intercept", "1", -1, 1).value;
    m.g_slope_per_nm = r.quantity("scattering.g_slope", "nm^-1", -1e-2, 1e-2).value;

    m.refractive_index = r.quantity("geometry.refractive_index", "1", 1.0, 3.0).value;
    m.exit = r.string("geometry.exit", {"index_matched", "fresnel"}) == "fresnel"
                 ? ExitBoundary::Fresnel
                 : ExitBoundary::IndexMatched;

    auto range = [&](const std::string& key, const std::string& unit, double lo, double hi) {
        auto [a, b] = r.range("ranges." + key, unit, lo, hi);
        return ParameterRange{a, b};
    };
    // Fractions are strictly positive: the warps (cube and fourth roots) and the inverse's
    // log-space refinement need V > 0.
    m.melanin = range("melanin", "1", 1e-6, 1);
    m.eumelanin_ratio = range("eumelanin_ratio", "1", 0, 1);
    m.blood = range("blood", "1", 1e-6, 1);
    m.oxygenation = range("oxygenation", "1", 0, 1);
    m.thickness_um = range("thickness_um", "um", 1, 5000);

    m.spectrum_start_nm = r.quantity("spectrum.start", "nm", 200, 3000).value;
    m.spectrum_stop_nm = r.quantity("spectrum.stop", "nm", 200, 3000).value;
    m.spectrum_step_nm = r.quantity("spectrum.step", "nm", 0.1, 500).value;
    if (!(m.spectrum_stop_nm > m.spectrum_start_nm))
        r.fail("spectrum.stop", "stop " + std::to_string(m.spectrum_stop_nm) +
                                    " nm must exceed start " + std::to_string(m.spectrum_start_nm) + " nm");
    m.skin_prior = read_skin_prior(r);
    r.finish();
    return m;
}

}  // namespace

ModelConfig parse_model_config(const std::string& text, const std::string& name,
                               const std::string& base_dir) {
    TomlReader r = TomlReader::from_string(text, name);
    ModelConfig m = parse(r, base_dir);
    m.source_path = name;
    m.source_text = text;
    return m;
}

ModelConfig load_model_config(const std::string& path) {
    const std::string text = read_input_text(path, InputKind::toml);  // bounded (core/input_limits.h)
    auto dir = std::filesystem::path(path).parent_path();
    return parse_model_config(text, path, dir.empty() ? "." : dir.string());
}

const char* exit_boundary_name(ExitBoundary b) {
    return b == ExitBoundary::Fresnel ? "fresnel" : "index_matched";
}

}  // namespace skinspace
