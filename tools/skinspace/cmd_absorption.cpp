// skinspace absorption: the layer absorption and scattering of one tone, as CSV.
#include <cstdio>

#include "cli_errors.h"
#include "commands.h"
#include "core/wavelength_grid.h"
#include "physics/skin_optics.h"

namespace skinspace::cli {

void add_absorption_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "absorption",
        "Print mu_a of epidermis and dermis, mu_s and g of one tone per wavelength (CSV: "
        "wavelength_nm,mu_a_epi_per_cm,mu_a_derm_per_cm,mu_s_per_cm,g; natural-log cm^-1)");
    struct Opts {
        SkinParams p;
        std::string wavelengths = "380:1000:2";
        std::string model;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("--melanin", o->p.melanin, "melanosome volume fraction V_m (0.001-1)")->required();
    cmd->add_option("--eumelanin-ratio", o->p.eumelanin_ratio, "eumelanin share phi_m (0.001-1)")->required();
    cmd->add_option("--blood", o->p.blood, "blood volume fraction V_b (0.001-1)")->required();
    cmd->add_option("--oxygenation", o->p.oxygenation, "oxy-haemoglobin share s (0.001-1)")->required();
    cmd->add_option("--wavelengths", o->wavelengths,
                    "START:STOP:STEP or a list, nm (default 380:1000:2)");
    cmd->add_option("--model", o->model, "model config (default config/model.toml)");
    cmd->callback([o]() {
        const std::vector<double> wl = usage_checked([&] { return parse_wavelengths_nm(o->wavelengths); });
        SkinOptics optics = load_skin_optics(o->model);
        SkinParams p = o->p;
        p.thickness_um = optics.config().thickness_um.min;  // unused by the absorption
        check_tone_options(optics, p, wl);
        std::printf("wavelength_nm,mu_a_epi_per_cm,mu_a_derm_per_cm,mu_s_per_cm,g\n");
        for (double l : wl)
            std::printf("%.9g,%.9g,%.9g,%.9g,%.9g\n", l, optics.mu_a_epidermis_per_cm(p, l),
                        optics.mu_a_dermis_per_cm(p, l), optics.mu_s_per_cm(l), optics.g(l));
    });
}

}  // namespace skinspace::cli
