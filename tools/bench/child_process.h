#pragma once
// Runs a program (argv[0] a path) as a child process and measures it: wall seconds, peak RSS
// (getrusage of the child) and exit status. Shared by the end-to-end bench tools
// (texture_tool, udim_batch_tool). Blocking; one call at a time per thread.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

namespace skinspace::bench {

struct ChildRun {
    double seconds = 0;
    long peak_rss_kb = 0;
    int status = 0;  // exit status; -1 when killed by a signal
    double peak_rss_mb() const { return double(peak_rss_kb) / 1024.0; }
};

// stderr_path: when non-empty, the child's stderr goes to that file (truncated).
inline ChildRun run_child(const std::vector<std::string>& args, const std::string& stderr_path = "") {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
        if (!stderr_path.empty() && !std::freopen(stderr_path.c_str(), "w", stderr)) _exit(126);
        execv(argv[0], argv.data());
        std::perror("execv");
        _exit(127);
    }
    int status = 0;
    rusage ru{};
    wait4(pid, &status, 0, &ru);
    ChildRun r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.peak_rss_kb = ru.ru_maxrss;
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

}  // namespace skinspace::bench
