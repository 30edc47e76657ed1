#include "bake/mpi_bake.h"

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/resources.h"

#ifdef SKINSPACE_HAVE_MPI
#include <mpi.h>
#endif

namespace skinspace {

bool launched_by_mpi() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
        if (std::getenv(v)) return true;
    return false;
}

#ifndef SKINSPACE_HAVE_MPI

bool mpi_built() { return false; }

MpiBakeSummary run_bake_mpi(const BakeConfig&, const BakeOptions&) {
    throw std::runtime_error(
        "bake: started by an MPI launcher, but this skinspace was built without MPI; rebuild with "
        "cmake -DSKINSPACE_MPI=ON (Debian: libopenmpi-dev), or run it without mpirun/srun "
        "(--shard i/N + skinspace merge distribute a bake without MPI)");
}

#else

namespace {

// Message tags of the gather (rank r -> rank 0).
constexpr int kTagHeader = 1, kTagSize = 2, kTagBytes = 3;
// MPI counts are int: payloads go in pieces of at most 1 GiB.
constexpr uint64_t kMaxPiece = uint64_t(1) << 30;

// Header a rank sends: ok flag, record count (or message length when !ok), the rank's tallies.
struct RankHeader {
    uint64_t ok, count, computed, resumed, scatter_events;
};

void check_mpi(int rc, const char* what) {
    if (rc != MPI_SUCCESS) {
        char msg[MPI_MAX_ERROR_STRING];
        int len = 0;
        MPI_Error_string(rc, msg, &len);
        throw std::runtime_error(std::string("MPI: ") + what + " failed: " + std::string(msg, size_t(len)));
    }
}

void send_bytes(const std::string& s) {
    uint64_t n = s.size();
    check_mpi(MPI_Send(&n, 1, MPI_UINT64_T, 0, kTagSize, MPI_COMM_WORLD), "MPI_Send");
    for (uint64_t off = 0; off < n; off += kMaxPiece) {
        int piece = int(std::min(kMaxPiece, n - off));
        check_mpi(MPI_Send(s.data() + off, piece, MPI_CHAR, 0, kTagBytes, MPI_COMM_WORLD), "MPI_Send");
    }
}

std::string recv_bytes(int from) {
    uint64_t n = 0;
    check_mpi(MPI_Recv(&n, 1, MPI_UINT64_T, from, kTagSize, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
    std::string s(n, '\0');
    for (uint64_t off = 0; off < n; off += kMaxPiece) {
        int piece = int(std::min(kMaxPiece, n - off));
        check_mpi(MPI_Recv(&s[off], piece, MPI_CHAR, from, kTagBytes, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
                  "MPI_Recv");
    }
    return s;
}

// MPI_Finalize on every path out of run_bake_mpi, exceptions included.
struct MpiSession {
    MpiSession() {
        int provided = 0;
        // FUNNELED: only the main thread calls MPI; OpenMP threads only compute.
        check_mpi(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
    }
    ~MpiSession() { MPI_Finalize(); }
};

}  // namespace

bool mpi_built() { return true; }

MpiBakeSummary run_bake_mpi(const BakeConfig& c, const BakeOptions& o) {
    if (o.shard_count != 1)
        throw std::invalid_argument("bake: --shard " + std::to_string(o.shard_index) + "/" +
                                    std::to_string(o.shard_count) +
                                    " under mpirun: MPI already splits the wavelengths over the ranks; "
                                    "drop --shard, or run the shards without mpirun");
    auto t0 = std::chrono::steady_clock::now();
    MpiSession session;
    MpiBakeSummary out;
    check_mpi(MPI_Comm_rank(MPI_COMM_WORLD, &out.rank), "MPI_Comm_rank");
    check_mpi(MPI_Comm_size(MPI_COMM_WORLD, &out.ranks), "MPI_Comm_size");

    // Rank 0 locks the output before any work and holds the lock until the table is written, so
    // a second bake to it (under MPI or not) fails at once. One broadcast tells every rank the
    // outcome: on failure all stop here together, before any rank waits in the gather.
    std::unique_ptr<OutputLock> lock;
    std::string lock_error;
    if (out.rank == 0) try {
            lock = std::make_unique<OutputLock>(o.output);
        } catch (const std::exception& e) {
            lock_error = e.what();
        }
    int locked = lock_error.empty() ? 1 : 0;
    check_mpi(MPI_Bcast(&locked, 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Bcast");
    if (!locked) {
        if (out.rank == 0) throw std::runtime_error(lock_error);
        return out;  // rank 0 reports for all
    }

    BakeOptions mine = o;
    mine.shard_index = out.rank;
    mine.shard_count = out.ranks;
    mine.progress = o.progress && out.rank == 0;
    BakeSummary local;
    std::vector<WavelengthRecord> recs;
    std::string error;
    try {
        recs = bake_shard_records(c, mine, local);
    } catch (const std::exception& e) {
        error = e.what();
    }

    if (out.rank != 0) {
        RankHeader h{error.empty(), error.empty() ? recs.size() : 0, local.wavelengths_computed,
                     local.wavelengths_resumed, local.scatter_events};
        check_mpi(MPI_Send(&h, sizeof h, MPI_BYTE, 0, kTagHeader, MPI_COMM_WORLD), "MPI_Send");
        if (error.empty())
            for (auto& r : recs) send_bytes(serialize_record(r));
        else
            send_bytes(error);
        out.totals = local;
        return out;
    }

    // Rank 0: receive every rank's records (even after a failure, so no sender is left
    // blocked), then write the table if all ranks succeeded.
    size_t W = c.wavelengths_nm.size();
    std::vector<WavelengthRecord> all(W);
    std::vector<char> have(W, 0);
    std::string failures;
    if (!error.empty()) failures = "MPI rank 0 of " + std::to_string(out.ranks) + ": " + error;
    out.totals = local;
    auto place = [&](WavelengthRecord&& r, int from) {
        if (r.index >= W || r.identity != c.identity_hash() || have[r.index])
            throw std::runtime_error("MPI rank " + std::to_string(from) +
                                     " sent a record of another bake (are all ranks running the same "
                                     "skinspace and config?)");
        have[r.index] = 1;
        all[r.index] = std::move(r);
    };
    for (auto& r : recs) place(std::move(r), 0);
    for (int from = 1; from < out.ranks; ++from) {
        RankHeader h{};
        check_mpi(MPI_Recv(&h, sizeof h, MPI_BYTE, from, kTagHeader, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
                  "MPI_Recv");
        out.totals.wavelengths_computed += h.computed;
        out.totals.wavelengths_resumed += h.resumed;
        out.totals.scatter_events += h.scatter_events;
        if (!h.ok) {
            std::string msg = recv_bytes(from);
            if (failures.empty())  // the first failure; the others are usually the same
                failures = "MPI rank " + std::to_string(from) + " of " + std::to_string(out.ranks) + ": " + msg;
            continue;
        }
        std::string where = "record from MPI rank " + std::to_string(from);
        for (uint64_t i = 0; i < h.count; ++i) {
            std::string bytes = recv_bytes(from);
            size_t pos = 0;
            place(parse_record(bytes, pos, where), from);
        }
    }
    if (!failures.empty()) throw std::runtime_error(failures);
    for (size_t w = 0; w < W; ++w)
        if (!have[w])
            throw std::logic_error("MPI bake: wavelength index " + std::to_string(w) + " was baked by no rank");
    write_baked_table(c, o, all);
    out.totals.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

#endif

}  // namespace skinspace
