// texture_tool: end-to-end texture inversion, as a user runs it (issue 6 acceptance).
//
// usage: texture_tool [--size N=4096] [--repeats R=3] [--method cache|flann] [--table T]
//                     [--dir DIR] [--cli PATH] [--extra "ARGS"]
//
// Writes an N x N half-float EXR (the demo's synthetic face, rendered through the forward map,
// ZIP-compressed, scene-linear) into DIR (default a temporary directory, removed at the end),
// then runs `skinspace invert IMAGE -o maps.exr --method M -q` R times as a child process and
// prints each run's wall time and peak resident memory (the child's ru_maxrss), then the
// medians. The first run is preceded by one untimed run so the RGB cache exists
// (`<table>.cache`) and the files are in the page cache: the timed runs measure read,
// convert, invert, write, not the one-off cache build.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <omp.h>

#include "core/paths.h"
#include "image/demo.h"
#include "image/demo_face.h"
#include "child_process.h"
#include "image/exr_layers.h"
#include "inverse/maps_csv.h"

using namespace skinspace;

namespace {

using bench::ChildRun;
using Run = ChildRun;
using bench::run_child;

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0 : v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) try {
    int size = 4096, repeats = 3;
    std::string method = "cache", table, dir, cli = SKINSPACE_TOOL_CLI_PATH, extra;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
            return argv[++i];
        };
        if (a == "--size") size = std::stoi(next());
        else if (a == "--repeats") repeats = std::stoi(next());
        else if (a == "--method") method = next();
        else if (a == "--table") table = next();
        else if (a == "--dir") dir = next();
        else if (a == "--cli") cli = next();
        else if (a == "--extra") extra = next();
        else throw std::invalid_argument("unknown argument '" + a + "' (see the header of texture_tool.cpp)");
    }
    const bool temp = dir.empty();
    if (temp) dir = (std::filesystem::temp_directory_path() / ("skinspace_texture_" + std::to_string(getpid()))).string();
    std::filesystem::create_directories(dir);
    const std::string input = dir + "/face_" + std::to_string(size) + ".exr", output = dir + "/maps.exr";

    set_exr_threads(omp_get_max_threads());
    if (!std::filesystem::exists(input)) {
        ForwardMap forward(load_map_table(table));
        const FaceMaps face = synthesize_face(size, size, 1);
        const size_t n = size_t(size) * size_t(size);
        std::array<const float*, kParamCount> p{};
        for (int d = 0; d < kParamCount; ++d) p[size_t(d)] = face.params[size_t(d)].data();
        std::vector<float> rgb(3 * n);
        render_albedo(forward, p, face.occlusion.data(), n, rgb.data());
        std::vector<float> planes(3 * n);
        for (size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) planes[size_t(c) * n + i] = rgb[3 * i + size_t(c)];
        LayeredExrWriter w(input, {0, 0, size - 1, size - 1}, {{"R", true}, {"G", true}, {"B", true}});
        w.write_rows(size, {planes.data(), planes.data() + n, planes.data() + 2 * n});
        w.commit();
    }
    std::printf("texture_tool: %d x %d half-float EXR (%.1f MB), method %s, %d threads\n", size, size,
                double(std::filesystem::file_size(input)) / 1e6, method.c_str(), omp_get_max_threads());
    std::vector<std::string> args = {cli, "invert", input, "-o", output, "--method", method, "-q"};
    if (!table.empty()) args.insert(args.end(), {"--table", table});
    if (!extra.empty()) args.push_back(extra);
    const Run warm = run_child(args);
    if (warm.status != 0) throw std::runtime_error("the warm-up run failed (exit " + std::to_string(warm.status) + ")");
    std::printf("  warm-up %.2f s (includes a cache build if there was none), peak RSS %.0f MB\n", warm.seconds,
                warm.peak_rss_mb());
    std::vector<double> secs, rss;
    for (int r = 0; r < repeats; ++r) {
        const Run run = run_child(args);
        if (run.status != 0) throw std::runtime_error("run " + std::to_string(r) + " failed");
        secs.push_back(run.seconds);
        rss.push_back(run.peak_rss_mb());
        std::printf("  run %d: %.2f s, peak RSS %.0f MB\n", r + 1, run.seconds, run.peak_rss_mb());
    }
    std::printf("median: %.2f s end-to-end (read, convert, invert, write), peak RSS %.0f MB, output %.1f MB\n",
                median(secs), median(rss), double(std::filesystem::file_size(output)) / 1e6);
    if (temp) std::filesystem::remove_all(dir);
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "texture_tool: error: %s\n", e.what());
    return 1;
}
