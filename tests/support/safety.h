#pragma once
// Helpers of the file-safety matrix (tests/cli/file_safety_test.cpp, damaged_input_test.cpp):
// run the CLI measuring its peak RSS, snapshot a directory's files and bytes, list leftovers.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "support/cli.h"
#include "support/temp_dir.h"

namespace skinspace::testing {

struct MeasuredResult : CliResult {
    long peak_rss_kb = 0;  // of the skinspace process (the shell execs it)
};

// Runs `env_prefix cli args` through /bin/sh with `exec`, so that wait4's ru_maxrss is the CLI's
// own peak resident set. stdout / stderr go to files in `scratch_dir`.
inline MeasuredResult run_measured(const std::string& args, const std::string& scratch_dir,
                                   const std::string& env_prefix = "") {
    const std::string out = scratch_dir + "/cli.out", err = scratch_dir + "/cli.err";
    const std::string cmd = env_prefix + " exec '" + cli_path() + "' " + args + " > '" + out + "' 2> '" + err + "'";
    MeasuredResult r;
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
        ::_exit(127);
    }
    int status = 0;
    struct rusage ru {};
    ::wait4(pid, &status, 0, &ru);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.peak_rss_kb = ru.ru_maxrss;
    r.out = slurp(out);
    r.err = slurp(err);
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return r;
}

// Every entry of `dir` (recursively; symlinks and nodes not followed) -> its bytes (regular
// files) or a tag of its type, so a test can say "nothing changed, nothing was added".
// (Recursion by hand: a symlink loop in `dir` is an entry like any other, never resolved.)
inline void snapshot_into(const std::filesystem::path& root, const std::filesystem::path& dir,
                          std::map<std::string, std::string>& s) {
    for (const auto& e : std::filesystem::directory_iterator(dir)) {
        const auto st = std::filesystem::symlink_status(e.path());
        const std::string name = e.path().lexically_relative(root).string();
        if (std::filesystem::is_symlink(st)) s[name] = "symlink -> " + std::filesystem::read_symlink(e.path()).string();
        else if (std::filesystem::is_regular_file(st)) s[name] = slurp(e.path().string());
        else if (std::filesystem::is_directory(st)) {
            s[name] = "<dir>";
            snapshot_into(root, e.path(), s);
        }
        else if (std::filesystem::is_character_file(st)) s[name] = "<char device>";
        else if (std::filesystem::is_fifo(st)) s[name] = "<fifo>";
        else s[name] = "<other>";
    }
}
inline std::map<std::string, std::string> snapshot(const std::string& dir) {
    std::map<std::string, std::string> s;
    snapshot_into(dir, dir, s);
    return s;
}

// The one-line error contract: exactly one stderr line, "skinspace: error: " + needle, and the
// exit status: 1 (kExitRuntimeError) for what the files or the machine get wrong, 2
// (kExitUsageError) for what the command line alone gets wrong (tools/skinspace/cli_errors.h).
inline constexpr int kRuntimeError = 1, kUsageError = 2;
inline void expect_one_line_error(const CliResult& r, const std::string& needle, const std::string& what,
                                  int exit_code = kRuntimeError) {
    EXPECT_EQ(r.exit_code, exit_code) << what << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("skinspace: error: ", 0), 0u) << what << "\n" << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << what << ": expected '" << needle << "' in: " << r.err;
    EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << what << ": more than one line: " << r.err;
}

// Bakes the file-safety tests' tiny table (3 x 2 x 3 x 2 x 2 nodes, 2000 walks, 380-1000 nm in
// 40 nm steps, seed 5) into dir/t.h5 by the CLI, with a coarse RGB cache beside it (16^3, so
// that image inversions by the default method load it: the full 64^3 one, every point solved,
// takes ~60 s here and over 10 min under ASan), and returns its path; an empty path (with a
// test failure) when the bake fails.
inline std::string bake_tiny_table(const TempDir& dir) {
    const std::string cfg = dir.file("bake.toml"), table = dir.file("t.h5");
    std::ofstream(cfg) << "[bake]\nmodel = \"" << root() << "/config/model.toml\"\nseed = 5\n"
                       << "walks = 2000\npca_components = 4\nwavelengths = \"380:1000:40\"\n"
                       << "[grid.melanin]\nnodes = 3\nwarp = \"cbrt\"\n[grid.eumelanin_ratio]\nnodes = 2\nwarp = \"linear\"\n"
                       << "[grid.blood]\nnodes = 3\nwarp = \"quartic_root\"\n[grid.oxygenation]\nnodes = 2\nwarp = \"linear\"\n"
                       << "[grid.thickness_um]\nnodes = 2\nwarp = \"sqrt\"\n";
    const auto r = run_cli("bake --quiet --config '" + cfg + "' -o '" + table + "'", dir.path());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    if (r.exit_code != 0) return std::string();
    const auto c = run_cli("build-cache --table '" + table + "' --resolution 16", dir.path());
    EXPECT_EQ(c.exit_code, 0) << c.err;
    return c.exit_code == 0 ? table : std::string();
}

}  // namespace skinspace::testing
