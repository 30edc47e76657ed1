// udim_batch_tool: a 4-tile UDIM set inverted in one call (`invert 'face.<UDIM>.exr' -o
// 'maps.<UDIM>.exr'`), tiles one after another (--parallel-tiles 1) and P at a time
// (--parallel-tiles P, each with its share of the threads), against 4 separate calls, each loading
// the table and cache again. Prints, side by side, the median wall seconds over the repetitions
// and the peak RSS (the largest child's, from wait4) of the three ways; the repetitions
// interleave the ways, so that a change in the machine's load hits all of them.
//
//   udim_batch_tool [--size N (default 1024)] [--tiles T (default 4)] [--table lut/default.h5]
//                   [--method cache] [--parallel P (default 2)] [--reps R (default 3)]
//                   [--dir DIR (default a temp dir, removed)]
// Runs the skinspace CLI it was built with ($SKINSPACE_CLI overrides); OMP_NUM_THREADS and
// OMP_WAIT_POLICY pass through to it (printed). A warm-up call first builds the table's cache
// when it is missing, so no way pays for that.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <algorithm>
#include <filesystem>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

#include "child_process.h"
#include "image/exr_layers.h"

namespace fs = std::filesystem;

namespace {

using skinspace::bench::ChildRun;
using Run = ChildRun;

Run run(const std::vector<std::string>& args) { return skinspace::bench::run_child(args); }

void write_tile(const std::string& path, int n, int tile) {
    std::vector<float> r(size_t(n) * n), g(r.size()), b(r.size());
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            const size_t i = size_t(y) * n + x;
            const float t = float(x + y) / float(2 * n), u = float((x * 7 + y * 13 + tile * 5) % 97) / 97.0f;
            r[i] = 0.25f + 0.25f * t + 0.02f * u;
            g[i] = 0.14f + 0.12f * t + 0.015f * u;
            b[i] = 0.10f + 0.08f * t + 0.01f * u;
        }
    skinspace::LayeredExrWriter w(path, {0, 0, n - 1, n - 1}, {{"R", true}, {"G", true}, {"B", true}});
    w.write_rows(n, {r.data(), g.data(), b.data()});
    w.commit();
}

}  // namespace

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// One way of running the set, over the repetitions.
struct Way {
    std::vector<double> seconds;
    long peak_rss_kb = 0;
    int status = 0;
    void add(const Run& r) {
        seconds.push_back(r.seconds);
        peak_rss_kb = std::max(peak_rss_kb, r.peak_rss_kb);
        status |= r.status;
    }
};

int main(int argc, char** argv) {
    int size = 1024, tiles = 4, parallel = 2, reps = 3;
    std::string table, method = "cache", dir;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = argv[i], v = argv[i + 1];
        if (k == "--size") size = std::atoi(v.c_str());
        else if (k == "--tiles") tiles = std::atoi(v.c_str());
        else if (k == "--table") table = v;
        else if (k == "--method") method = v;
        else if (k == "--dir") dir = v;
        else if (k == "--parallel") parallel = std::max(1, std::atoi(v.c_str()));
        else if (k == "--reps") reps = std::max(1, std::atoi(v.c_str()));
        else {
            std::fprintf(stderr, "udim_batch_tool: unknown option %s\n", k.c_str());
            return 2;
        }
    }
    if (argc % 2 == 0) {
        std::fprintf(stderr, "udim_batch_tool: every option takes a value (see the header of udim_batch_tool.cpp)\n");
        return 2;
    }
    const char* env = std::getenv("SKINSPACE_CLI");
    const std::string cli = env ? env : SKINSPACE_TOOL_CLI_PATH;
    const bool temp = dir.empty();
    if (temp) dir = (fs::temp_directory_path() / ("udim_batch_" + std::to_string(getpid()))).string();
    fs::create_directories(dir);
    for (int t = 0; t < tiles; ++t) write_tile(dir + "/face." + std::to_string(1001 + t) + ".exr", size, t);
    std::vector<std::string> common = {"--method", method, "-q"};
    if (!table.empty()) common.insert(common.end(), {"--table", table});
    auto with = [&](std::vector<std::string> a) {
        a.insert(a.begin(), cli);
        a.insert(a.end(), common.begin(), common.end());
        return a;
    };
    // Warm-up: builds the cache if missing; also warms the page cache for both sides.
    run(with({"invert", dir + "/face.1001.exr", "-o", dir + "/warm.exr"}));
    Way sequential, concurrent, separate;
    const std::string par = std::to_string(parallel);
    for (int rep = 0; rep < reps; ++rep) {
        sequential.add(run(with({"invert", dir + "/face.<UDIM>.exr", "-o", dir + "/seq.<UDIM>.exr", "--parallel-tiles", "1"})));
        concurrent.add(run(with({"invert", dir + "/face.<UDIM>.exr", "-o", dir + "/par.<UDIM>.exr", "--parallel-tiles", par})));
        Run all;
        for (int t = 0; t < tiles; ++t) {
            const std::string id = std::to_string(1001 + t);
            const Run r = run(with({"invert", dir + "/face." + id + ".exr", "-o", dir + "/single." + id + ".exr"}));
            all.seconds += r.seconds;
            all.peak_rss_kb = std::max(all.peak_rss_kb, r.peak_rss_kb);
            all.status |= r.status;
        }
        separate.add(all);
    }
    int written = 0;
    for (int t = 0; t < tiles; ++t)
        written += fs::exists(dir + "/seq." + std::to_string(1001 + t) + ".exr") &&
                           fs::exists(dir + "/par." + std::to_string(1001 + t) + ".exr")
                       ? 1
                       : 0;
    const char* omp_threads = std::getenv("OMP_NUM_THREADS");
    const char* omp_wait = std::getenv("OMP_WAIT_POLICY");
    std::printf("udim_batch_tool: %d tiles of %d x %d, method %s, %d repetitions (median wall), OMP_NUM_THREADS=%s "
                "OMP_WAIT_POLICY=%s\n",
                tiles, size, size, method.c_str(), reps, omp_threads ? omp_threads : "(unset)",
                omp_wait ? omp_wait : "(unset)");
    std::printf("  %-34s %9s %14s %5s\n", "way", "wall s", "peak RSS MB", "exit");
    auto line = [&](const std::string& name, const Way& w) {
        std::printf("  %-34s %9.2f %14.0f %5d\n", name.c_str(), median(w.seconds), w.peak_rss_kb / 1024.0, w.status);
    };
    line("one call, tiles in sequence", sequential);
    line("one call, " + par + " tiles in flight", concurrent);
    line(std::to_string(tiles) + " separate calls (sum)", separate);
    std::printf("  %d of %d tiles written by both one-call ways\n", written, tiles);
    const bool ok = sequential.status == 0 && concurrent.status == 0 && separate.status == 0 && written == tiles;
    if (temp) fs::remove_all(dir);
    return ok ? 0 : 1;
}
