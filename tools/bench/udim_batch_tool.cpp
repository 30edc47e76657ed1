// udim_batch_tool: a 4-tile UDIM set inverted in one call (`invert 'face.<UDIM>.exr' -o
// 'maps.<UDIM>.exr'`) against 4 separate calls, each loading the table and cache again.
// Prints wall seconds and peak RSS (the largest child's, from wait4) of both ways.
//
//   udim_batch_tool [--size N (default 1024)] [--tiles T (default 4)] [--table lut/default.h5]
//                   [--method cache] [--dir DIR (default a temp dir, removed)]
// Runs the skinspace CLI it was built with ($SKINSPACE_CLI overrides). A warm-up call first
// builds the table's cache when it is missing, so neither side pays for that.
#include <chrono>
#include <cstdio>
#include <cstdlib>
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

int main(int argc, char** argv) {
    int size = 1024, tiles = 4;
    std::string table, method = "cache", dir;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string k = argv[i], v = argv[i + 1];
        if (k == "--size") size = std::atoi(v.c_str());
        else if (k == "--tiles") tiles = std::atoi(v.c_str());
        else if (k == "--table") table = v;
        else if (k == "--method") method = v;
        else if (k == "--dir") dir = v;
        else {
            std::fprintf(stderr, "udim_batch_tool: unknown option %s\n", k.c_str());
            return 2;
        }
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
    const Run batch = run(with({"invert", dir + "/face.<UDIM>.exr", "-o", dir + "/batch.<UDIM>.exr"}));
    Run separate;
    for (int t = 0; t < tiles; ++t) {
        const std::string id = std::to_string(1001 + t);
        const Run r = run(with({"invert", dir + "/face." + id + ".exr", "-o", dir + "/single." + id + ".exr"}));
        separate.seconds += r.seconds;
        separate.peak_rss_kb = std::max(separate.peak_rss_kb, r.peak_rss_kb);
        separate.status |= r.status;
    }
    int written = 0;
    for (int t = 0; t < tiles; ++t) written += fs::exists(dir + "/batch." + std::to_string(1001 + t) + ".exr") ? 1 : 0;
    std::printf("udim_batch_tool: %d tiles of %d x %d, method %s\n", tiles, size, size, method.c_str());
    std::printf("  one call (<UDIM>):  wall %.2f s, peak RSS %.0f MB, exit %d, %d maps files written\n", batch.seconds,
                batch.peak_rss_kb / 1024.0, batch.status, written);
    std::printf("  %d separate calls:  wall %.2f s, peak RSS %.0f MB (largest call), exit %d\n", tiles, separate.seconds,
                separate.peak_rss_kb / 1024.0, separate.status);
    std::printf("  one call saves %.2f s (%.0f%%)\n", separate.seconds - batch.seconds,
                100.0 * (separate.seconds - batch.seconds) / std::max(1e-9, separate.seconds));
    if (temp) fs::remove_all(dir);
    return batch.status == 0 && separate.status == 0 && written == tiles ? 0 : 1;
}
