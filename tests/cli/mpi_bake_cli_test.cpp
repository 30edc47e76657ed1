// `mpirun -np 2 skinspace bake` (src/table/mpi_bake.h) against the single-process bake.
// Needs a build with -DSKINSPACE_MPI=ON (tools/setup.sh builds one); skipped otherwise.
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include "support/cli.h"
#include "support/temp_dir.h"
#include "table/table_io.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

#ifdef SKINSPACE_MPIEXEC
constexpr const char* kMpiexec = SKINSPACE_MPIEXEC;
#else
constexpr const char* kMpiexec = "";
#endif

std::string write_config(const testing::TempDir& dir, int walks = 2000, const std::string& name = "bake.toml") {
    std::string p = dir.file(name);
    std::ofstream(p) << "[bake]\nmodel = \"" << testing::root() << "/config/model.toml\"\nseed = 9\nwalks = " << walks
                     << "\npca_components = 4\nwavelengths = \"400:1000:60\"\n"
                     << "[grid.melanin]\nnodes = 3\nwarp = \"cbrt\"\n[grid.eumelanin_ratio]\nnodes = 2\nwarp = \"linear\"\n"
                     << "[grid.blood]\nnodes = 3\nwarp = \"quartic_root\"\n[grid.oxygenation]\nnodes = 2\nwarp = \"linear\"\n"
                     << "[grid.thickness_um]\nnodes = 2\nwarp = \"sqrt\"\n";
    return p;
}

// `mpirun -np ranks skinspace ARGS`, as root too (CI containers), more ranks than cores allowed.
testing::CliResult run_mpi(int ranks, const std::string& args, const std::string& scratch) {
    std::string out = scratch + "/mpi.out", err = scratch + "/mpi.err";
    std::string cmd = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 timeout 600 '" +
                      std::string(kMpiexec) + "' -np " + std::to_string(ranks) + " --oversubscribe '" +
                      testing::cli_path() + "' " + args + " > '" + out + "' 2> '" + err + "'";
    int status = std::system(cmd.c_str());
    testing::CliResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = testing::slurp(out);
    r.err = testing::slurp(err);
    return r;
}

std::string mpi_command(int ranks, const std::string& args) {
    return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 exec '" + std::string(kMpiexec) +
           "' -np " + std::to_string(ranks) + " --oversubscribe '" + testing::cli_path() + "' " + args;
}

// A bake left running in the background (`sh -c "exec CMD"`: the pid is the bake's or
// mpirun's); stopped with SIGTERM (mpirun passes it to its ranks) when the test is done.
class Background {
public:
    explicit Background(const std::string& cmd) {
        m_pid = ::fork();
        if (m_pid == 0) {
            ::execl("/bin/sh", "sh", "-c", (cmd + " > /dev/null 2>&1").c_str(), static_cast<char*>(nullptr));
            ::_exit(127);
        }
    }
    ~Background() {
        ::kill(m_pid, SIGTERM);
        int status = 0;
        ::waitpid(m_pid, &status, 0);
    }
    bool running() const { return ::waitpid(m_pid, nullptr, WNOHANG) == 0; }

private:
    pid_t m_pid = -1;
};

// Waits until `lock` names its holder's pid (OutputLock writes it after flock succeeds), or
// the holder stopped; false then.
bool wait_for_lock(const std::string& lock, const Background& holder) {
    while (holder.running()) {
        if (!testing::slurp(lock).empty()) return true;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

// Every dataset and every provenance field except the two clocks (created_utc, wall_time_s).
void expect_identical_tables(const std::string& a_path, const std::string& b_path) {
    SkinTable a = read_table(a_path), b = read_table(b_path);
    EXPECT_EQ(a.wavelengths_nm, b.wavelengths_nm);
    for (size_t i = 0; i < a.grid.axes.size(); ++i) EXPECT_EQ(a.grid.axes[i].values(), b.grid.axes[i].values());
    EXPECT_EQ(a.mean_ln_r, b.mean_ln_r);
    EXPECT_EQ(a.basis, b.basis);
    EXPECT_EQ(a.coefficients, b.coefficients);
    EXPECT_EQ(a.full_spectra, b.full_spectra);
    EXPECT_EQ(a.spectra_stderr, b.spectra_stderr);
    EXPECT_EQ(a.xyz, b.xyz);
    EXPECT_EQ(a.rgb_linear, b.rgb_linear);
    EXPECT_EQ(a.lab, b.lab);
    const TableProvenance &p = a.provenance, &q = b.provenance;
    EXPECT_EQ(p.model_toml, q.model_toml);
    EXPECT_EQ(p.bake_toml, q.bake_toml);
    EXPECT_EQ(p.seed, q.seed);
    EXPECT_EQ(p.walks_per_wavelength, q.walks_per_wavelength);
    EXPECT_EQ(p.walks_capped, q.walks_capped);
    EXPECT_EQ(p.bias_bound, q.bias_bound);
    EXPECT_EQ(p.pca_rms_error, q.pca_rms_error);
    EXPECT_EQ(p.pca_max_abs_error, q.pca_max_abs_error);
}

class MpiBakeCli : public ::testing::Test {
protected:
    void SetUp() override {
#ifndef SKINSPACE_HAVE_MPI
        GTEST_SKIP() << "built without -DSKINSPACE_MPI=ON";
#endif
        // An MPI build must be able to prove its MPI bake: a missing mpiexec is a failure.
        if (!fs::exists(kMpiexec)) FAIL() << "MPI build, but no mpiexec was found at configure time";
    }
};

TEST_F(MpiBakeCli, TwoRanksWriteTheSingleProcessTable) {
    testing::TempDir dir;
    std::string cfg = write_config(dir);
    auto r = run_cli("bake --quiet --config '" + cfg + "' -o '" + dir.file("single.h5") + "'", dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_mpi(2, "bake --config '" + cfg + "' -o '" + dir.file("mpi.h5") + "'", dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("bake: 2 MPI ranks"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("11 wavelengths computed, 0 resumed"), std::string::npos) << r.err;
    expect_identical_tables(dir.file("single.h5"), dir.file("mpi.h5"));
    EXPECT_FALSE(fs::exists(dir.file("mpi.h5.ckpt")));
}

TEST_F(MpiBakeCli, ResumesFromCheckpointsOfAnotherRun) {
    // A run that stopped after shard 0/2's wavelengths (its checkpoints kept) stands in for a
    // killed MPI run: the MPI rerun must reuse them, whichever rank owns which wavelength.
    testing::TempDir dir;
    std::string cfg = write_config(dir);
    auto r = run_cli("bake --quiet --config '" + cfg + "' -o '" + dir.file("single.h5") + "'", dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::string out = dir.file("resumed.h5");
    r = run_cli("bake --quiet --keep-checkpoints --shard 0/2 --config '" + cfg + "' -o '" + out + "'", dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    r = run_mpi(3, "bake --config '" + cfg + "' -o '" + out + "'", dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("5 wavelengths computed, 6 resumed"), std::string::npos) << r.err;
    expect_identical_tables(dir.file("single.h5"), out);
}

TEST_F(MpiBakeCli, ShardUnderMpirunIsAClearError) {
    testing::TempDir dir;
    std::string cfg = write_config(dir);
    auto r = run_mpi(2, "bake --shard 0/2 --config '" + cfg + "' -o '" + dir.file("x.h5") + "'", dir.path());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("MPI already splits the wavelengths"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir.file("x.h5")));
}

// Issue 17: a second bake to an output being baked fails at once with a clear message, under
// MPI too (rank 0 holds OUTPUT.lock for the whole bake and tells the other ranks). The holder
// bakes 2e6 walks a wavelength (a minute of work) and is stopped once the second run has failed.
TEST_F(MpiBakeCli, SecondBakeToAnOutputAnMpiBakeHoldsFailsAtOnce) {
    testing::TempDir dir;
    const std::string slow = write_config(dir, 2000000, "slow.toml"), out = dir.file("t.h5");
    Background holder(mpi_command(2, "bake --quiet --config '" + slow + "' -o '" + out + "'"));
    ASSERT_TRUE(wait_for_lock(out + ".lock", holder)) << "the MPI bake never took its lock";
    const std::string holder_pid = testing::slurp(out + ".lock");
    // The second run's config is the quick one: without the lock it would finish (exit 0) soon.
    const auto r = run_cli("bake --quiet --config '" + write_config(dir) + "' -o '" + out + "'", dir.path());
    EXPECT_EQ(r.exit_code, 1) << r.err;
    EXPECT_NE(r.err.find("another run is writing '" + out + "'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("held by pid " + holder_pid), std::string::npos) << r.err;
    EXPECT_TRUE(holder.running()) << "the second run must not disturb the first";
    EXPECT_EQ(testing::slurp(out + ".lock"), holder_pid);
}

TEST_F(MpiBakeCli, MpiBakeToAnOutputAnotherBakeHoldsFailsAtOnceOnEveryRank) {
    testing::TempDir dir;
    const std::string slow = write_config(dir, 2000000, "slow.toml"), out = dir.file("t.h5");
    Background holder("exec '" + testing::cli_path() + "' bake --quiet --config '" + slow + "' -o '" + out + "'");
    ASSERT_TRUE(wait_for_lock(out + ".lock", holder)) << "the bake never took its lock";
    // A deadlock (a rank left waiting for rank 0) would be exit 124 here, not a hung test.
    const auto r = run_mpi(2, "bake --quiet --config '" + write_config(dir) + "' -o '" + out + "'", dir.path());
    EXPECT_NE(r.exit_code, 0) << r.err;
    const std::string message = "skinspace: error: another run is writing '" + out + "'";
    const size_t first = r.err.find(message);
    EXPECT_NE(first, std::string::npos) << r.err;
    EXPECT_EQ(r.err.find(message, first + 1), std::string::npos) << "one message (rank 0's), not one per rank:\n" << r.err;
    EXPECT_TRUE(holder.running());
    EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace skinspace
