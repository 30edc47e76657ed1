// skinspace demo: a synthetic face with known maps, inverted, with the recovery error of
// every map printed.
#include <cstdio>

#include <omp.h>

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
    std::string table;
    cmd->add_option("-o,--output", o->out_dir, "output directory (default ./skinspace_demo)");
    cmd->add_option("--table", o->table_path, "table file (default lut/default.h5)");
    cmd->add_option("--size", o->width, "image width and height in pixels (default 1024)")->check(CLI::Range(8, 16384));
    cmd->add_option("--seed", o->seed, "seed of the synthetic face");
    cmd->add_option("--method", o->method, "cache (default) | flann | mlp (weights <table stem>_mlp.bin)");
    cmd->add_flag("--previews", o->previews, "also write PNG previews of the recovered maps");
    cmd->add_flag("-q,--quiet", [o](int64_t) { o->progress = false; }, "no progress on stderr");
    cmd->callback([o]() {
        o->height = o->width;
        if (o->method != "cache" && o->method != "flann" && o->method != "mlp")
            throw std::invalid_argument("--method '" + o->method + "' is not one of: cache, flann, mlp");
        set_exr_threads(omp_get_max_threads());
        InverseMap inverse(std::make_shared<const ForwardMap>(load_map_table(o->table_path)));
        std::unique_ptr<RgbCache> cache;
        if (o->method == "cache")
            cache = std::make_unique<RgbCache>(load_or_build_full_cache(inverse, o->table_path, o->progress));
        if (o->table_path.empty()) o->table_path = default_table_path();
        std::unique_ptr<SkinMlp> mlp;
        if (o->method == "mlp") {
            mlp = std::make_unique<SkinMlp>(SkinMlp::load(mlp_path_for(o->table_path), &inverse.forward().table()));
            o->mlp = mlp.get();
        }
        const DemoReport r = run_demo(inverse, cache.get(), *o);
        std::fputs(format_demo_report(r).c_str(), stdout);
    });
}

}  // namespace skinspace::cli
