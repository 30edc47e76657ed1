// exr_write_tool: the maps EXR write alone, as invert_texture streams it: an existing maps file
// is read into memory (every channel as float, its HALF / FLOAT types kept), then written again
// R times in strips, for each compression asked. Prints wall seconds, CPU seconds (this process,
// all threads) and the file size per run, and the medians.
//
// usage: exr_write_tool MAPS.exr [--repeats R=3] [--strip-rows N=64] [--threads T=cores]
//                       [--compressions piz,zip,...] [--out PATH=<tmp>/exr_write_tool.exr]
//                       [--drop NAMES]  (channels or layers "uncertainty.", comma-separated, left out)
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "image/exr_layers.h"

using namespace skinspace;

namespace {

double cpu_seconds() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: exr_write_tool MAPS.exr [--repeats R] [--strip-rows N] [--threads T] "
                             "[--compressions piz,zip,...] [--out PATH]\n");
        return 2;
    }
    const std::string input = argv[1];
    int repeats = 3, strip_rows = 64, threads = int(std::max(1u, std::thread::hardware_concurrency()));
    std::string compressions = "piz", drop;
    std::string out = (std::filesystem::temp_directory_path() / "exr_write_tool.exr").string();
    for (int i = 2; i + 1 < argc; i += 2) {
        const std::string a = argv[i], v = argv[i + 1];
        if (a == "--repeats") repeats = std::atoi(v.c_str());
        else if (a == "--strip-rows") strip_rows = std::atoi(v.c_str());
        else if (a == "--threads") threads = std::atoi(v.c_str());
        else if (a == "--compressions") compressions = v;
        else if (a == "--out") out = v;
        else if (a == "--drop") drop = v;
        else {
            std::fprintf(stderr, "exr_write_tool: unknown option %s\n", a.c_str());
            return 2;
        }
    }
    LayeredExrReader in(input);
    const int width = in.width(), height = in.height();
    std::vector<ExrChannelSpec> channels;
    std::vector<std::vector<float>> planes;
    std::vector<std::string> names;
    for (const std::string& name : in.channel_names()) {
        bool dropped = false;
        std::stringstream d(drop);
        for (std::string pre; std::getline(d, pre, ',');)
            dropped |= !pre.empty() && name.compare(0, pre.size(), pre) == 0 && (pre.back() == '.' || name == pre);
        if (dropped) continue;
        names.push_back(name);
        channels.push_back({name, in.channel_is_half(name)});
        planes.emplace_back(size_t(width) * size_t(height));
    }
    std::vector<float*> dst;
    for (auto& p : planes) dst.push_back(p.data());
    in.read_rows(0, height, names, dst);
    std::printf("%s: %d x %d, %zu channels; strips of %d rows, %d OpenEXR threads\n", input.c_str(), width, height,
                channels.size(), strip_rows, threads);
    set_exr_threads(threads);
    std::stringstream list(compressions);
    for (std::string c; std::getline(list, c, ',');) {
        std::vector<double> walls, cpus;
        for (int r = 0; r < repeats; ++r) {
            const auto t0 = std::chrono::steady_clock::now();
            const double c0 = cpu_seconds();
            ExrWriteOptions opt;
            opt.compression = c;
            LayeredExrWriter w(out, in.data_window(), channels, opt);
            for (int row0 = 0; row0 < height; row0 += strip_rows) {
                const int rows = std::min(strip_rows, height - row0);
                std::vector<const float*> p;
                for (auto& pl : planes) p.push_back(pl.data() + size_t(row0) * size_t(width));
                w.write_rows(rows, p);
            }
            const auto tc = std::chrono::steady_clock::now();
            w.commit();
            const double commit_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - tc).count();
            const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            const double cpu = cpu_seconds() - c0;
            walls.push_back(wall);
            cpus.push_back(cpu);
            std::printf("%s run %d: wall %.2f s (commit: flush, fsync, rename %.2f s), cpu %.2f s, %.1f MB\n", c.c_str(), r + 1, wall, commit_s, cpu,
                        double(std::filesystem::file_size(out)) / 1e6);
            std::fflush(stdout);
        }
        std::printf("MEDIAN %s: wall %.2f s, cpu %.2f s\n", c.c_str(), median(walls), median(cpus));
    }
    std::filesystem::remove(out);
    return 0;
}
