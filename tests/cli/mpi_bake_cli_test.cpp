// `mpirun -np 2 skinspace bake` (src/table/mpi_bake.h) against the single-process bake.
// Needs a build with -DSKINSPACE_MPI=ON (tools/setup.sh builds one); skipped otherwise.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>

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

std::string write_config(const testing::TempDir& dir) {
    std::string p = dir.file("bake.toml");
    std::ofstream(p) << "[bake]\nmodel = \"" << testing::root() << "/config/model.toml\"\nseed = 9\nwalks = 2000"
                     << "\npca_components = 4\nwavelengths = \"400:1000:60\"\n"
                     << "[grid.melanin]\nnodes = 3\nwarp = \"cbrt\"\n[grid.eumelanin_ratio]\nnodes = 2\nwarp = \"linear\"\n"
                     << "[grid.blood]\nnodes = 3\nwarp = \"quartic_root\"\n[grid.oxygenation]\nnodes = 2\nwarp = \"linear\"\n"
                     << "[grid.thickness_um]\nnodes = 2\nwarp = \"sqrt\"\n";
    return p;
}

// `mpirun -np ranks skinspace ARGS`, as root too (CI containers), more ranks than cores allowed.
testing::CliResult run_mpi(int ranks, const std::string& args, const std::string& scratch) {
    std::string out = scratch + "/mpi.out", err = scratch + "/mpi.err";
    std::string cmd = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1 '" +
                      std::string(kMpiexec) + "' -np " + std::to_string(ranks) + " --oversubscribe '" +
                      testing::cli_path() + "' " + args + " > '" + out + "' 2> '" + err + "'";
    int status = std::system(cmd.c_str());
    testing::CliResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = testing::slurp(out);
    r.err = testing::slurp(err);
    return r;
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

}  // namespace
}  // namespace skinspace
