// skinspace bake: Monte Carlo -> table (resumable, shardable, MPI under mpirun/srun).
#include <cstdio>

#include "commands.h"
#include "core/paths.h"
#include "bake/bake.h"
#include "bake/mpi_bake.h"

namespace skinspace::cli {

void add_bake_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "bake",
        "Simulate the skin model (white Monte Carlo) and bake the table: spectra, standard "
        "errors, XYZ / linear sRGB / CIELAB per grid node, provenance, checksums (HDF5).\n"
        "Resumable: rerun the same command after an interruption; finished wavelengths are "
        "kept in OUTPUT.ckpt/. With --shard i/N only every N-th wavelength is baked into a "
        "shard file; `skinspace merge` joins the N shard files into the table. Under "
        "`mpirun -np R` (or srun) of a build with -DSKINSPACE_MPI=ON the ranks share the "
        "wavelengths and rank 0 writes the table, identical to a single-process bake.");
    struct Opts {
        std::string config, output, shard;
        bool quiet = false, keep = false;
    };
    auto o = std::make_shared<Opts>();
    o->config = config_dir() + "/default.toml";
    cmd->add_option("--config", o->config, "bake config (default config/default.toml)");
    cmd->add_option("-o,--output", o->output, "output table (.h5), or shard file with --shard")->required();
    cmd->add_option("--shard", o->shard, "i/N: bake shard i (0-based) of N");
    cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
    cmd->add_flag("--keep-checkpoints", o->keep, "keep OUTPUT.ckpt/ after success");
    cmd->callback([o]() {
        BakeConfig c = load_bake_config(o->config);
        BakeOptions b;
        b.output = o->output;
        b.progress = !o->quiet;
        b.keep_checkpoints = o->keep;
        if (!o->shard.empty()) {
            int i = -1, n = -1;
            char extra;
            if (std::sscanf(o->shard.c_str(), "%d/%d%c", &i, &n, &extra) != 2)
                throw std::invalid_argument("--shard '" + o->shard + "': expected i/N, e.g. 0/4");
            b.shard_index = i;
            b.shard_count = n;
        }
        BakeSummary s;
        if (launched_by_mpi()) {
            MpiBakeSummary m = run_bake_mpi(c, b);
            if (m.rank != 0) return;  // rank 0 reports for all
            s = m.totals;
            if (!o->quiet) std::fprintf(stderr, "bake: %d MPI ranks\n", m.ranks);
        } else {
            s = run_bake(c, b);
        }
        if (!o->quiet)
            std::fprintf(stderr, "bake: wrote %s (%zu wavelengths computed, %zu resumed, %.1f s, %.3g scattering events)\n",
                         o->output.c_str(), s.wavelengths_computed, s.wavelengths_resumed, s.wall_time_s,
                         double(s.scatter_events));
    });
}

void add_merge_command(CLI::App& app) {
    auto* cmd = app.add_subcommand("merge", "Join the shard files of `bake --shard i/N` into one table");
    struct Opts {
        std::vector<std::string> shards;
        std::string output;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("shards", o->shards, "shard files (all N, any order)")->required();
    cmd->add_option("-o,--output", o->output, "output table (.h5)")->required();
    cmd->callback([o]() { merge_shards(o->shards, o->output); });
}

}  // namespace skinspace::cli
