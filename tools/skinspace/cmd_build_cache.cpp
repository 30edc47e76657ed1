// skinspace build-cache: precompute the inverse on a lattice over the skin gamut (RgbCache).
#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "cli_errors.h"
#include "commands.h"
#include "core/output_policy.h"
#include "core/paths.h"
#include "inverse/maps_csv.h"
#include "inverse/rgb_cache.h"

namespace skinspace::cli {

void add_build_cache_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "build-cache",
        "Precompute the inverse (kNN + fit, as `skinspace invert --method flann`) on a resolution^3 "
        "lattice in log luminance and log chromaticity over the table's skin gamut (down to "
        "occlusion --min-occlusion), for `skinspace invert --method cache`. The file records the "
        "table it was built from; a cache of another table is refused.");
    struct Opts {
        std::string table, output;
        int resolution = RgbCacheOptions{}.resolution;
        double min_occlusion = RgbCacheOptions{}.min_occlusion;
        bool quiet = false;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("--table", o->table, "table file (default lut/default.h5)");
    cmd->add_option("--resolution", o->resolution, "lattice points per axis, 4..512 (default 64)")->check(CLI::Range(4, 512));
    cmd->add_option("--min-occlusion", o->min_occlusion, "darkest occlusion the lattice covers, (0, 1] (default 0.2)");
    cmd->add_option("-o,--output", o->output, "cache file (default <table>.cache; written atomically)");
    cmd->add_flag("-q,--quiet", o->quiet, "no progress or summary on stderr");
    cmd->callback([o]() {
        if (!(o->min_occlusion > 0 && o->min_occlusion <= 1))
            throw UsageError("--min-occlusion " + std::to_string(o->min_occlusion) + " is outside (0, 1] (default 0.2)");
        const std::string table = o->table.empty() ? default_table_path() : o->table;
        const std::string out = o->output.empty() ? cache_path_for(table) : o->output;
        refuse_output_over_inputs({out}, {table});
        check_output_folder(out);  // before the lattice is solved (minutes at the default 64^3)
        auto t0 = std::chrono::steady_clock::now();
        InverseMap inverse(std::make_shared<const ForwardMap>(load_colour_table(table)));  // no spectra needed
        RgbCacheOptions opt;
        opt.resolution = o->resolution;
        opt.min_occlusion = o->min_occlusion;
        opt.progress = !o->quiet;
        RgbCache cache = RgbCache::build(inverse, opt);
        cache.save(out);
        double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (!o->quiet)
            std::fprintf(stderr, "build-cache: wrote %s (%d^3 lattice, %zu solved points, %.1f s)\n", out.c_str(),
                     cache.resolution(), cache.solved_points(), s);
    });
}

}  // namespace skinspace::cli
