// skinspace simulate: Monte Carlo reflectance spectrum of one tone, CSV on stdout.
#include <cstdio>

#include "cli_errors.h"
#include "commands.h"
#include "core/wavelength_grid.h"
#include "bake/simulate_tone.h"

namespace skinspace::cli {

void add_simulate_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "simulate",
        "Monte Carlo diffuse reflectance of one tone (CSV: wavelength_nm,R,stderr). "
        "white = scattering-only walks reweighted by absorption (as the bake); analog = "
        "absorption along the walk (the reference).");
    struct Opts {
        SkinParams p;
        unsigned long long walks = 100000, seed = 1;
        std::string estimator = "white", boundary, wavelengths = "380:1000:2", model;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("--melanin", o->p.melanin, "melanosome volume fraction V_m (0.001-1)")->required();
    cmd->add_option("--eumelanin-ratio", o->p.eumelanin_ratio, "eumelanin share phi_m (0.001-1)")->required();
    cmd->add_option("--blood", o->p.blood, "blood volume fraction V_b (0.001-1)")->required();
    cmd->add_option("--oxygenation", o->p.oxygenation, "oxy-haemoglobin share s (0.001-1)")->required();
    cmd->add_option("--thickness-um", o->p.thickness_um, "epidermis thickness, um (10-350)")->required();
    cmd->add_option("--walks", o->walks, "random walks per wavelength (default 100000)");
    cmd->add_option("--estimator", o->estimator, "white | analog (default white)");
    cmd->add_option("--boundary", o->boundary, "index-matched | fresnel (default: the model config's)");
    cmd->add_option("--seed", o->seed, "RNG seed (default 1)");
    cmd->add_option("--wavelengths", o->wavelengths, "START:STOP:STEP or list, nm (default 380:1000:2)");
    cmd->add_option("--model", o->model, "model config (default config/model.toml)");
    cmd->callback([o]() {
        // The options first (usage errors, exit 2), then the model file (runtime errors).
        if (!o->boundary.empty() && o->boundary != "fresnel" && o->boundary != "index-matched" && o->boundary != "index_matched")
            throw UsageError("--boundary '" + o->boundary + "' is not one of: index-matched, fresnel");
        if (o->walks < 100) throw UsageError("--walks " + std::to_string(o->walks) + " is too few (>= 100)");
        // A negative --walks wraps to ~1.8e19 in the unsigned option: refuse it by its size.
        if (o->walks > (1ull << 40))
            throw UsageError("--walks " + std::to_string((long long)o->walks) +
                             " is out of range: give 100 .. 1099511627776 walks per wavelength");
        const Estimator estimator = usage_checked([&] { return parse_estimator(o->estimator); });
        const std::vector<double> wavelengths = usage_checked([&] { return parse_wavelengths_nm(o->wavelengths); });
        SkinOptics optics = load_skin_optics(o->model);
        check_tone_options(optics, o->p, wavelengths);
        ExitBoundary b = optics.config().exit;
        if (o->boundary == "fresnel") b = ExitBoundary::Fresnel;
        else if (o->boundary == "index-matched" || o->boundary == "index_matched") b = ExitBoundary::IndexMatched;
        ToneSimulation s = simulate_tone(optics, o->p, wavelengths, o->walks, estimator, b, o->seed);
        std::printf("wavelength_nm,R,stderr\n");
        for (size_t i = 0; i < s.wavelengths_nm.size(); ++i)
            std::printf("%.9g,%.9g,%.9g\n", s.wavelengths_nm[i], s.estimates[i].R, s.estimates[i].R_stderr);
    });
}

}  // namespace skinspace::cli
