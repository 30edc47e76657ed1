// skinspace demo: a synthetic face with known maps, inverted, with the recovery error of
// every map printed.
#include <cstdio>

#include <omp.h>

#include "cli_errors.h"
#include "commands.h"
#include "mlp/skin_mlp.h"
#include "core/paths.h"
#include "image/demo.h"
#include "image/exr_layers.h"
#include "inverse/maps_csv.h"

namespace skinspace::cli {

void add_demo_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "demo",
        "Build a synthetic face-like albedo from known maps (freckles, a mole, lips, stubble, creases with "
        "occlusion), invert it like a user image and print the recovery error of every map and the closure.");
    auto o = std::make_shared<DemoOptions>();
    auto method = std::make_shared<std::string>("cache");
    cmd->add_option("-o,--output", o->out_dir, "output directory (default ./skinspace_demo)");
    cmd->add_option("--table", o->table_path, "table file (default lut/default.h5)");
    cmd->add_option("--size", o->width, "image width and height in pixels (default 1024)")->check(CLI::Range(8, 16384));
    cmd->add_option("--seed", o->seed, "seed of the synthetic face");
    cmd->add_option("--method", *method, "inverse method: " + inverse_method_names() + " (default cache; mlp: weights <table stem>_mlp.bin)");
    cmd->add_flag("--previews", o->previews, "also write PNG previews of the recovered maps");
    cmd->add_flag("-q,--quiet", [o](int64_t) { o->progress = false; }, "no progress on stderr");
    cmd->callback([o, method]() {
        o->height = o->width;
        InverterSetup setup;
        setup.method = usage_checked([&] { return parse_inverse_method(*method); });
        setup.table_path = o->table_path;
        setup.progress = o->progress;
        set_exr_threads(omp_get_max_threads());
        const auto inverter = make_inverter(setup);
        if (o->table_path.empty()) o->table_path = default_table_path();
        const DemoReport r = run_demo(*inverter, *o);
        std::fputs(format_demo_report(r).c_str(), stdout);
    });
}

}  // namespace skinspace::cli
