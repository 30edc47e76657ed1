// skinspace bake: Monte Carlo -> table (resumable, shardable, MPI under mpirun/srun).
#include <algorithm>
#include <cstdio>
#include <memory>

#include "cli_errors.h"
#include "commands.h"
#include "core/output_policy.h"
#include "core/format.h"
#include "core/input_limits.h"
#include "core/paths.h"
#include "core/resources.h"
#include "bake/bake.h"
#include "bake/mpi_bake.h"

namespace skinspace::cli {

// Random walks (wavelengths x walks per wavelength) above which a bake asks for --yes: ~1300
// times the shipped config (311 x 5e5 = 1.6e8 walks), i.e. days of CPU time.
constexpr double kConfirmWalks = 2e11;

void add_bake_command(CLI::App& app) {
    auto* cmd = app.add_subcommand(
        "bake",
        "Simulate the skin model (white Monte Carlo) and bake the table: spectra, standard "
        "errors, XYZ / linear sRGB / CIELAB per grid node, provenance, checksums (HDF5).\n"
        "Resumable: rerun the same command after an interruption; finished wavelengths are "
        "kept in OUTPUT.ckpt/. With --shard i/N only every N-th wavelength is baked into a "
        "shard file; `skinspace merge` joins the N shard files into the table. Under "
        "`mpirun -np R` (or srun) of a build with -DSKINSPACE_MPI=ON the ranks share the "
        "wavelengths and rank 0 writes the table, identical to a single-process bake.\n"
        "Checked before any work: the output is a writable file path not being written by another bake (lock "
        "OUTPUT.lock), the memory estimate fits the machine (else --force), and the bake is at most 2e11 random walks "
        "(wavelengths x walks per wavelength; the shipped config is 1.6e8) unless --yes.");
    struct Opts {
        std::string config, output, shard;
        bool quiet = false, keep = false, force = false, yes = false;
    };
    auto o = std::make_shared<Opts>();
    o->config = config_dir() + "/default.toml";
    cmd->add_option("--config", o->config, "bake config (default config/default.toml)");
    cmd->add_option("-o,--output", o->output, "output table (.h5), or shard file with --shard")->required();
    cmd->add_option("--shard", o->shard, "i/N: bake shard i (0-based) of N");
    cmd->add_flag("--quiet", o->quiet, "no progress on stderr");
    cmd->add_flag("--keep-checkpoints", o->keep, "keep OUTPUT.ckpt/ after success");
    cmd->add_flag("--force", o->force, "bake even when the memory estimate exceeds the machine's memory");
    cmd->add_flag("--yes", o->yes, "bake even when it is projected over the confirmation threshold (see below)");
    cmd->callback([o]() {
        int shard_i = 0, shard_n = 1;
        if (!o->shard.empty()) {
            char extra;
            if (std::sscanf(o->shard.c_str(), "%d/%d%c", &shard_i, &shard_n, &extra) != 2)
                throw UsageError("--shard '" + o->shard + "': expected i/N, e.g. 0/4");
            if (shard_n < 1 || shard_i < 0 || shard_i >= shard_n)
                throw UsageError("--shard '" + o->shard + "': need 0 <= i < N, e.g. 0/4 .. 3/4");
        }
        refuse_output_over_inputs({o->output}, {o->config});
        if (resolve_output(o->output).kind != OutputKind::replace_atomically)
            throw std::invalid_argument("bake -o '" + o->output + "': a table is written next to its checkpoints; "
                                        "give a file path (not a device, FIFO or -)");
        BakeConfig c = load_bake_config(o->config);
        // Before any work: what the records and the assembled table hold (float R and its
        // standard error per node and wavelength, the float table, the double PCA workspace).
        const double nodes = double(c.grid.node_count()), wavelengths = double(c.wavelengths_nm.size());
        check_memory_budget(uint64_t(std::min(nodes * wavelengths * 24.0 + nodes * 256.0, 1.8e19)),
                            "bake of " + format_number(nodes, 6) + " nodes x " + format_number(wavelengths, 6) +
                                " wavelengths",
                            "use fewer grid nodes or wavelengths", o->force);
        const double walks = wavelengths * double(c.walks_per_wavelength);
        if (walks > kConfirmWalks && !o->yes)
            throw std::invalid_argument("this bake is " + format_number(walks, 3) + " random walks (" +
                                        format_number(wavelengths, 6) + " wavelengths x " +
                                        std::to_string(c.walks_per_wavelength) + "), over the threshold of " +
                                        format_number(kConfirmWalks, 3) +
                                        " (days of CPU time); check the config's wavelength step, or give --yes");
        std::unique_ptr<OutputLock> lock;  // under MPI rank 0 takes it and tells the others (mpi_bake.h)
        if (!launched_by_mpi()) lock = std::make_unique<OutputLock>(o->output);
        BakeOptions b;
        b.output = o->output;
        b.progress = !o->quiet;
        b.keep_checkpoints = o->keep;
        if (!o->shard.empty()) {
            b.shard_index = shard_i;
            b.shard_count = shard_n;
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
    cmd->callback([o]() {
        refuse_output_over_inputs({o->output}, o->shards);
        for (const std::string& shard : o->shards) check_input_file(shard, InputKind::table);  // bounded, no FIFO hang
        merge_shards(o->shards, o->output);
    });
}

}  // namespace skinspace::cli
