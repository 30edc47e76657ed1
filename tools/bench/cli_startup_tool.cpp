// cli_startup_tool: the start-up cost of whole CLI command lines, e.g. one colour through
// `skinspace invert --rgb-csv one.csv -o out.csv` (issue 13's acceptance figure: <= 0.3 s wall,
// <= 100 MB peak RSS once the cache exists) or `skinspace --version`. Each command line runs N
// times as a child process (fork / exec, wait4: wall seconds and the child's peak RSS); the
// runs of the command lines alternate (A B A B ...), so a change in the machine's load hits
// all of them alike. Prints per command line the median and min wall seconds and the median
// and max peak RSS (MB = 2^20 bytes; ru_maxrss is in KiB), and whether every run exited 0.
//
//   cli_startup_tool [--runs N (default 21)] [--warmup W (default 2)] -- PROGRAM ARGS... [::: PROGRAM ARGS...]...
//
// PROGRAM is a path (execv, no PATH search). The W warm-up rounds (not counted) fill the page
// cache for every command line. The children inherit the environment (OMP_* included) and the
// working directory; their stdout and stderr go to /dev/null (a command that fails is shown by
// its exit status: rerun it by hand to see why). Exit status 0 when every run exited 0.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace {

struct Run {
    double seconds = 0;
    long peak_rss_kb = 0;
    int status = 0;  // exit status; -1 when killed by a signal
};

// As tools/bench/child_process.h, with the child's output sent to /dev/null (a start-up
// measurement should not include a terminal's speed).
Run run_quiet(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const pid_t pid = fork();
    if (pid < 0) {
        std::perror("cli_startup_tool: fork");
        std::exit(1);
    }
    if (pid == 0) {
        const int null = ::open("/dev/null", O_WRONLY);
        if (null >= 0) {
            ::dup2(null, 1);
            ::dup2(null, 2);
        }
        ::execv(argv[0], argv.data());
        _exit(127);
    }
    int status = 0;
    rusage ru{};
    ::wait4(pid, &status, 0, &ru);
    Run r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.peak_rss_kb = ru.ru_maxrss;
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    if (v.empty()) return 0.0;
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

struct Command {
    std::vector<std::string> args;
    std::vector<double> seconds, rss_mb;
    int failures = 0;
    int last_status = 0;
};

int usage(const char* why) {
    std::fprintf(stderr,
                 "cli_startup_tool: %s\nusage: cli_startup_tool [--runs N] [--warmup W] -- PROGRAM ARGS... "
                 "[::: PROGRAM ARGS...]...\n",
                 why);
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    int runs = 21, warmup = 2;
    int i = 1;
    for (; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--") {
            ++i;
            break;
        }
        if (i + 1 >= argc) return usage(("option " + a + " needs a value").c_str());
        if (a == "--runs") runs = std::atoi(argv[++i]);
        else if (a == "--warmup") warmup = std::atoi(argv[++i]);
        else return usage(("unknown option " + a).c_str());
    }
    if (runs < 1 || warmup < 0) return usage("--runs must be >= 1 and --warmup >= 0");
    std::vector<Command> commands(1);
    for (; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == ":::") commands.emplace_back();
        else commands.back().args.push_back(a);
    }
    for (const Command& c : commands)
        if (c.args.empty()) return usage("an empty command line (give PROGRAM ARGS after -- and after each :::)");
    for (int w = 0; w < warmup; ++w)
        for (Command& c : commands) run_quiet(c.args);
    for (int r = 0; r < runs; ++r)
        for (Command& c : commands) {
            const Run x = run_quiet(c.args);
            c.seconds.push_back(x.seconds);
            c.rss_mb.push_back(double(x.peak_rss_kb) / 1024.0);
            if (x.status != 0) {
                ++c.failures;
                c.last_status = x.status;
            }
        }
    std::printf("cli_startup_tool: %d runs per command line, alternating, after %d warm-up round(s)\n", runs, warmup);
    std::printf("  %9s %9s %13s %13s %6s  %s\n", "median s", "min s", "median RSS MB", "max RSS MB", "fails", "command");
    int failed = 0;
    for (const Command& c : commands) {
        std::string line;
        for (const std::string& a : c.args) line += (line.empty() ? "" : " ") + a;
        std::printf("  %9.3f %9.3f %13.1f %13.1f %6d  %s\n", median(c.seconds),
                    *std::min_element(c.seconds.begin(), c.seconds.end()), median(c.rss_mb),
                    *std::max_element(c.rss_mb.begin(), c.rss_mb.end()), c.failures, line.c_str());
        if (c.failures) {
            std::printf("             (last failing exit status %d)\n", c.last_status);
            ++failed;
        }
    }
    return failed ? 1 : 0;
}
