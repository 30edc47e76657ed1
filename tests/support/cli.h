#pragma once
// Running the skinspace binary from tests: $SKINSPACE_CLI (set by CTest) with arguments,
// capturing stdout and stderr into files of a temp dir.
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace skinspace::testing {

struct CliResult {
    int exit_code = -1;
    std::string out, err;
};

inline std::string cli_path() {
    const char* p = std::getenv("SKINSPACE_CLI");
    return p ? p : SKINSPACE_CLI_PATH;
}

inline std::string slurp(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

// `args` is appended to the binary path as shell text (quote paths yourself).
inline CliResult run_cli(const std::string& args, const std::string& scratch_dir) {
    std::string out = scratch_dir + "/cli.out", err = scratch_dir + "/cli.err";
    std::string cmd = "'" + cli_path() + "' " + args + " > '" + out + "' 2> '" + err + "'";
    int status = std::system(cmd.c_str());
    CliResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

}  // namespace skinspace::testing
