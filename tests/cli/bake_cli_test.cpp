// The bake, merge, info and simulate commands as a user runs them.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <gtest/gtest.h>
#include <signal.h>
#include <thread>
#include <unistd.h>

#include "support/cli.h"
#include "support/temp_dir.h"
#include "table/table_io.h"

namespace skinspace {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;

std::string write_config(const testing::TempDir& dir, int walks, const std::string& wavelengths) {
    std::string p = dir.file("bake.toml");
    std::ofstream(p) << "[bake]\nmodel = \"" << testing::root() << "/config/model.toml\"\nseed = 5\nwalks = " << walks
                     << "\npca_components = 4\nwavelengths = \"" << wavelengths << "\"\n"
                     << "[grid.melanin]\nnodes = 3\nwarp = \"cbrt\"\n[grid.eumelanin_ratio]\nnodes = 2\nwarp = \"linear\"\n"
                     << "[grid.blood]\nnodes = 3\nwarp = \"quartic_root\"\n[grid.oxygenation]\nnodes = 2\nwarp = \"linear\"\n"
                     << "[grid.thickness_um]\nnodes = 2\nwarp = \"sqrt\"\n";
    return p;
}

void expect_same(const std::string& a, const std::string& b) {
    SkinTable x = read_table(a), y = read_table(b);
    EXPECT_EQ(x.coefficients, y.coefficients);
    EXPECT_EQ(x.spectra_stderr, y.spectra_stderr);
    EXPECT_EQ(x.lab, y.lab);
}

TEST(BakeCli, KillDashNineThenResumeGivesIdenticalTable) {
    testing::TempDir dir;
    std::string cfg = write_config(dir, 4000, "380:1000:40");
    ASSERT_EQ(run_cli("bake --quiet --config '" + cfg + "' -o '" + dir.file("ref.h5") + "'", dir.path()).exit_code, 0);

    std::string out = dir.file("killed.h5");
    pid_t pid = fork();
    if (pid == 0) {
        execl(testing::cli_path().c_str(), "skinspace", "bake", "--quiet", "--config", cfg.c_str(), "-o", out.c_str(),
              (char*)nullptr);
        _exit(127);
    }
    // Kill once a few wavelengths are checkpointed (and before the end).
    auto t0 = std::chrono::steady_clock::now();
    size_t done = 0;
    while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
        std::error_code ec;
        done = 0;
        for (auto& e : fs::directory_iterator(out + ".ckpt", ec)) done += e.path().extension() == ".bin";
        if (done >= 3) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status)) << "bake finished before it could be killed";
    EXPECT_FALSE(fs::exists(out)) << "a killed bake must not leave a table";
    auto r = run_cli("bake --config '" + cfg + "' -o '" + out + "'", dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.err.find("resumed"), std::string::npos);
    EXPECT_EQ(r.err.find(" 0 resumed"), std::string::npos) << r.err;
    expect_same(dir.file("ref.h5"), out);
}

TEST(BakeCli, ShardAndMergeCommands) {
    testing::TempDir dir;
    std::string cfg = write_config(dir, 2000, "400:1000:100");
    ASSERT_EQ(run_cli("bake --quiet --config '" + cfg + "' -o '" + dir.file("ref.h5") + "'", dir.path()).exit_code, 0);
    for (int i = 0; i < 2; ++i)
        ASSERT_EQ(run_cli("bake --quiet --shard " + std::to_string(i) + "/2 --config '" + cfg + "' -o '" +
                              dir.file("s" + std::to_string(i)) + "'", dir.path()).exit_code, 0);
    auto r = run_cli("merge '" + dir.file("s1") + "' '" + dir.file("s0") + "' -o '" + dir.file("m.h5") + "'", dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    expect_same(dir.file("ref.h5"), dir.file("m.h5"));
    r = run_cli("bake --shard 2/2 --config '" + cfg + "' -o '" + dir.file("x") + "'", dir.path());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.err.find("0 <= i < N"), std::string::npos) << r.err;
}

TEST(BakeCli, InfoReportsGoodAndCorruptTables) {
    testing::TempDir dir;
    std::string cfg = write_config(dir, 2000, "400:1000:100");
    std::string t = dir.file("t.h5");
    ASSERT_EQ(run_cli("bake --quiet --config '" + cfg + "' -o '" + t + "'", dir.path()).exit_code, 0);
    auto r = run_cli("info '" + t + "'", dir.path());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_NE(r.out.find("checksums: ok"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("walks per wavelength: 2000"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("model: the paper's model (Aliaga et al. 2023), config/model.toml"), std::string::npos) << r.out;
    r = run_cli("info --json '" + t + "'", dir.path());
    EXPECT_NE(r.out.find("\"intact\": true"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"name\": \"paper\""), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("\"seed\": 5"), std::string::npos) << r.out;
    // Flip a byte of the stored xyz dataset (find its bytes in the file).
    SkinTable tab = read_table(t);
    std::string bytes = testing::slurp(t);
    std::string needle(reinterpret_cast<const char*>(tab.basis.data()), tab.basis.size() * 4);
    size_t at = bytes.find(needle);
    ASSERT_NE(at, std::string::npos);
    bytes[at + 9] = char(bytes[at + 9] ^ 4);
    std::ofstream(dir.file("bad.h5"), std::ios::binary) << bytes;
    r = run_cli("info '" + dir.file("bad.h5") + "'", dir.path());
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.out.find("FAILED"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("'basis'"), std::string::npos) << r.err;
}

TEST(BakeCli, BadConfigIsAClearError) {
    testing::TempDir dir;
    std::string cfg = write_config(dir, 2000, "400:1000:100");
    std::string text = testing::slurp(cfg);
    text.replace(text.find("nodes = 3\nwarp = \"cbrt\""), 9, "nodes = -3");
    std::ofstream(cfg) << text;
    auto r = run_cli("bake --config '" + cfg + "' -o '" + dir.file("t.h5") + "'", dir.path());
    EXPECT_EQ(r.exit_code, 1);
    EXPECT_NE(r.err.find("grid.melanin.nodes"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("-3"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("[2, 512]"), std::string::npos) << r.err;
}

TEST(SimulateCli, WhiteAndAnalogAgreeForOneTone) {
    testing::TempDir dir;
    std::string common = "simulate --melanin 0.1 --eumelanin-ratio 0.7 --blood 0.05 --oxygenation 0.8 --thickness-um 80 "
                         "--walks 20000 --wavelengths 500,600,900";
    auto w = run_cli(common + " --estimator white", dir.path());
    ASSERT_EQ(w.exit_code, 0) << w.err;
    std::string white_out = w.out;
    auto a = run_cli(common + " --estimator analog --seed 2", dir.path());
    ASSERT_EQ(a.exit_code, 0) << a.err;
    std::istringstream ws(white_out), as(a.out);
    std::string lw, la;
    std::getline(ws, lw);
    std::getline(as, la);
    EXPECT_EQ(lw, "wavelength_nm,R,stderr");
    int rows = 0;
    while (std::getline(ws, lw) && std::getline(as, la)) {
        double l1, r1, s1, l2, r2, s2;
        ASSERT_EQ(std::sscanf(lw.c_str(), "%lf,%lf,%lf", &l1, &r1, &s1), 3);
        ASSERT_EQ(std::sscanf(la.c_str(), "%lf,%lf,%lf", &l2, &r2, &s2), 3);
        EXPECT_NEAR(r1, r2, 4 * std::hypot(s1, s2)) << l1;  // 4 sigma: 3 comparisons
        ++rows;
    }
    EXPECT_EQ(rows, 3);
    auto bad = run_cli("simulate --melanin 2 --eumelanin-ratio 0.7 --blood 0.05 --oxygenation 0.8 --thickness-um 80", dir.path());
    EXPECT_EQ(bad.exit_code, 2);  // a value of the command line: a usage error
    EXPECT_NE(bad.err.find("melanin = 2 is outside the model range [0.001, 1]"), std::string::npos) << bad.err;
    EXPECT_TRUE(bad.out.empty());
}

}  // namespace
}  // namespace skinspace
