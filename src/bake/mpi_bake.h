#pragma once
// The bake over MPI ranks: `mpirun -np R skinspace bake ...` (or `srun`) splits the
// wavelengths as `--shard r/R` would (rank r bakes index % R == r, with checkpoints in
// OUTPUT.ckpt/), sends the finished records to rank 0, and rank 0 alone finalises and writes
// the table. The records are the same bytes a single process computes (walk streams keyed by
// seed, wavelength and batch; see bake.h), so the table's datasets are identical to a
// single-process bake; only the provenance times (created_utc, wall_time_s) differ.
//
// Resuming: a rerun under any rank count (or without MPI) reuses every valid checkpoint in
// OUTPUT.ckpt/. The output folder must exist on every rank's node; use a shared file system
// so that all ranks see one OUTPUT.ckpt/ (with node-local folders a resume only reuses the
// checkpoints a node made itself).
//
// Errors: a rank that fails (bad config, unwritable output, full disk) reports its message to
// rank 0, which throws std::runtime_error "MPI rank r of R: ..." after every rank has finished;
// no table is written then. Only rank 0 throws for another rank's failure.
//
// The output lock (core/resources.h OutputLock, "OUTPUT.lock"): rank 0 takes it right after
// MPI_Init and holds it until the table is written; when another run holds it, rank 0 throws
// "another run is writing ..." and the other ranks return at once (no work, no deadlock).
#include "bake/bake.h"

namespace skinspace {

// True when this process was started by an MPI launcher: OpenMPI's mpirun/mpiexec
// (OMPI_COMM_WORLD_SIZE), a PMIx launcher such as `srun --mpi=pmix` (PMIX_RANK) or a PMI-1/2
// launcher such as MPICH's Hydra or `srun --mpi=pmi2` (PMI_SIZE). A plain run is not, and then
// skinspace never calls MPI_Init: an MPI build behaves exactly like one without MPI.
bool launched_by_mpi();

// True in a build with -DSKINSPACE_MPI=ON.
bool mpi_built();

struct MpiBakeSummary {
    BakeSummary totals;  // over all ranks (valid on rank 0)
    int rank = 0, ranks = 1;
};

// Initialises MPI, bakes this rank's wavelengths, gathers on rank 0, writes the table there,
// finalises MPI. `options.shard_count` must be 1 (--shard and MPI are alternatives); progress
// lines come from rank 0 only. Throws std::runtime_error in a build without MPI.
MpiBakeSummary run_bake_mpi(const BakeConfig& config, const BakeOptions& options);

}  // namespace skinspace
