#pragma once
// The table bake: white Monte Carlo per wavelength (src/mc), reweighted to every grid node
// (path_reweight.h), then colours and spectral compression (finalize_table), written as HDF5.
//
// Unit of work = one wavelength. Each finished wavelength is checkpointed to
// "<output>.ckpt/w<index>.bin" (checkpoint.h); a rerun after a crash or kill -9 reuses valid
// checkpoints and recomputes the rest, giving identical datasets. On success the table is
// written atomically and the checkpoint folder removed.
//
// Sharding: with shard_count = N > 1, this process bakes the wavelengths with
// index % N == shard_index and writes them to `output` as a shard file (records, not a table);
// `merge_shards` combines all N shard files into the table. Determinism: the walks of a
// wavelength are keyed by (seed, wavelength in pm, batch), and the reweighting is
// single-threaded per thickness, so a table depends only on its config and seed, never on
// thread, shard or process count.
//
// Throws std::runtime_error / std::invalid_argument with the file, key, value and range for a
// bad config, and for an unwritable output (checked before any Monte Carlo runs).
#include <functional>
#include <string>
#include <vector>

#include "bake/bake_config.h"
#include "bake/checkpoint.h"
#include "table/skin_table.h"

namespace skinspace {

struct BakeOptions {
    std::string output;         // table path (or shard file path)
    int shard_index = 0, shard_count = 1;
    bool progress = true;       // progress lines on stderr
    bool keep_checkpoints = false;
};

struct BakeSummary {
    size_t wavelengths_computed = 0, wavelengths_resumed = 0;
    double wall_time_s = 0;
    uint64_t scatter_events = 0;
};

BakeSummary run_bake(const BakeConfig& config, const BakeOptions& options);

// The Monte Carlo part of run_bake, shared with the MPI bake (mpi_bake.h): validates the
// options and the output folder, then bakes (or reads back from OUTPUT.ckpt/) the wavelengths
// with index % shard_count == shard_index. Returns them in index order and adds to *summary
// (wavelengths computed / resumed, scatter events). Writes only checkpoints, never `output`.
std::vector<WavelengthRecord> bake_shard_records(const BakeConfig& config, const BakeOptions& options,
                                                 BakeSummary& summary);

// The last step of a whole (unsharded) bake: finalize_table(records), written atomically to
// `options.output`, then OUTPUT.ckpt/ removed unless options.keep_checkpoints.
void write_baked_table(const BakeConfig& config, const BakeOptions& options,
                       const std::vector<WavelengthRecord>& records);

// Computes one wavelength's record (no I/O). Exposed for tests and benchmarks.
WavelengthRecord bake_wavelength(const BakeConfig& config, size_t wavelength_index);

// Colours (D65, 2-degree) from the full spectra and the PCA compression. `records` holds one
// record per wavelength, in wavelength order.
SkinTable finalize_table(const BakeConfig& config, const std::vector<WavelengthRecord>& records);

// Reads N shard files (any order), checks they come from the same config and together cover
// every wavelength exactly once, and writes the table. `config_text` provenance comes from
// the shards' bake config, which each shard file embeds.
void merge_shards(const std::vector<std::string>& shard_paths, const std::string& output,
                  bool progress = true);

}  // namespace skinspace
