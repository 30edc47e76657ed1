// capture_tool: end-to-end inversion of the shared real capture (issue 13 acceptance), as a user
// runs it: `skinspace invert face2_albedo.jpg [--mask face2_mask.jpg] --exposure auto -o maps.exr`.
//
// usage: capture_tool [--repeats R=3] [--methods cache,flann] [--captures DIR] [--cli PATH]
//                     [--extra "ARGS"] [--closure]
//
// DIR defaults to ../shared/data/captures beside the source tree. For each method and with /
// without the mask: one untimed run (the cache exists and the files sit in the page cache), then
// R timed runs as child processes. Prints each run's wall seconds, peak RSS (the child's
// ru_maxrss) and the split the CLI's summary reports (read / convert / invert / write, plus the
// exposure step = wall - the four - start-up), then the medians per configuration.
// --closure: after the masked cache run, `skinspace reconstruct` of its maps, and the dE00 of the
// reconstruction against the maps' albedo (the calibrated input) over the mask, computed here
// (own colorimetry: linear Rec.709 -> XYZ D65 -> CIELAB -> CIEDE2000, not fit.residual_de00):
// median, p95, p99, and the share of masked pixels flagged in gamut; plus the gain and the
// parameter maps' medians with and without --exposure auto.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "child_process.h"
#include "color/ciede2000.h"
#include "color/cielab.h"
#include "image/exr_layers.h"
#include "image/map_layers.h"

namespace fs = std::filesystem;
using namespace skinspace;

namespace {

struct Split {
    double read = 0, convert = 0, invert = 0, write = 0, gain = 1;
    bool ok = false;
};

std::string slurp(const std::string& path) {
    std::ifstream f(path);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

Split parse_summary(const std::string& err) {
    Split s;
    const auto p = err.find("seconds: read ");
    if (p != std::string::npos)
        s.ok = std::sscanf(err.c_str() + p, "seconds: read %lf convert %lf invert %lf write %lf", &s.read, &s.convert,
                           &s.invert, &s.write) == 4;
    const auto g = err.find("exposure: gain ");
    if (g != std::string::npos) std::sscanf(err.c_str() + g, "exposure: gain %lf", &s.gain);
    return s;
}

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double quantile(std::vector<double>& v, double q) {
    if (v.empty()) return 0;
    const size_t k = std::min(v.size() - 1, size_t(q * double(v.size())));
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return v[k];
}

std::vector<std::string> split_words(const std::string& s) {
    std::vector<std::string> out;
    std::istringstream in(s);
    for (std::string w; in >> w;) out.push_back(w);
    return out;
}

// Reads channel names of a multi-layer EXR, full image.
std::vector<std::vector<float>> read_planes(const std::string& path, const std::vector<std::string>& names, int& w, int& h) {
    LayeredExrReader r(path);
    w = r.width();
    h = r.height();
    std::vector<std::vector<float>> planes(names.size(), std::vector<float>(size_t(w) * size_t(h)));
    std::vector<float*> ptr;
    for (auto& p : planes) ptr.push_back(p.data());
    r.read_rows(0, h, names, ptr);
    return planes;
}

void print_param_medians(const std::string& label, const std::string& maps) {
    std::vector<std::string> names(kParamLayers.begin(), kParamLayers.end());
    names.push_back(kOcclusionLayer);
    names.push_back(kMaskLayer);
    int w = 0, h = 0;
    auto planes = read_planes(maps, names, w, h);
    const auto& mask = planes.back();
    std::printf("  parameter medians over the mask, %s:", label.c_str());
    for (size_t c = 0; c + 1 < names.size(); ++c) {
        std::vector<double> v;
        for (size_t i = 0; i < mask.size(); ++i)
            if (mask[i] > 0.5f) v.push_back(planes[c][i]);
        std::printf(" %s %.4g", names[c].c_str(), median(v));
    }
    std::printf("\n");
}

// IEC 61966-2-1 (sRGB) linear RGB -> XYZ, D65: the published matrix, not the project's derived one.
Eigen::Vector3d linear_srgb_to_xyz(const Eigen::Vector3d& rgb) {
    Eigen::Matrix3d m;
    m << 0.4124, 0.3576, 0.1805, 0.2126, 0.7152, 0.0722, 0.0193, 0.1192, 0.9505;
    return m * rgb;
}

void closure(const std::string& cli, const std::string& maps, const std::string& dir) {
    const std::string recon = dir + "/recon.exr";
    const auto r = bench::run_child({cli, "reconstruct", maps, "-o", recon, "-q"});
    if (r.status != 0) throw std::runtime_error("reconstruct failed");
    int w = 0, h = 0;
    auto a = read_planes(maps, {kAlbedoLayers[0], kAlbedoLayers[1], kAlbedoLayers[2], kMaskLayer, kInGamutLayer}, w, h);
    auto b = read_planes(recon, {"R", "G", "B"}, w, h);
    std::vector<double> de;
    size_t masked = 0, in_gamut = 0;
    const Eigen::Vector3d white = linear_srgb_to_xyz(Eigen::Vector3d::Ones());
    for (size_t i = 0; i < a[0].size(); ++i) {
        if (!(a[3][i] > 0.5f)) continue;
        ++masked;
        in_gamut += a[4][i] > 0.5f ? 1 : 0;
        const Eigen::Vector3d x(a[0][i], a[1][i], a[2][i]), y(b[0][i], b[1][i], b[2][i]);
        if (!(x.minCoeff() > 0) || !x.allFinite() || !y.allFinite()) continue;  // flagged bad pixels
        const Eigen::Vector3d lx = xyz_to_lab(linear_srgb_to_xyz(x), white), ly = xyz_to_lab(linear_srgb_to_xyz(y), white);
        de.push_back(ciede2000(lx, ly));
    }
    std::vector<double> d2 = de;
    std::printf("closure of reconstruct vs calibrated input over %zu masked pixels (%zu finite): dE00 median %.4f "
                "p95 %.4f p99 %.4f; in gamut %.3f %%\n",
                masked, de.size(), quantile(d2, 0.5), quantile(d2, 0.95), quantile(d2, 0.99),
                100.0 * double(in_gamut) / double(std::max<size_t>(1, masked)));
}

}  // namespace

int main(int argc, char** argv) {
    try {
        int repeats = 3;
        std::string methods = "cache,flann", captures = std::string(SKINSPACE_SOURCE_DIR) + "/../shared/data/captures";
        std::string cli = SKINSPACE_TOOL_CLI_PATH, extra;
        bool do_closure = false;
        for (int i = 1; i < argc; ++i) {
            const std::string k = argv[i];
            auto val = [&]() -> std::string {
                if (i + 1 >= argc) throw std::invalid_argument(k + " needs a value");
                return argv[++i];
            };
            if (k == "--repeats") repeats = std::max(1, std::stoi(val()));
            else if (k == "--methods") methods = val();
            else if (k == "--captures") captures = val();
            else if (k == "--cli") cli = val();
            else if (k == "--extra") extra = val();
            else if (k == "--closure") do_closure = true;
            else throw std::invalid_argument("unknown option " + k + " (see the header of tools/bench/capture_tool.cpp)");
        }
        const std::string image = captures + "/face2_albedo.jpg", mask = captures + "/face2_mask.jpg";
        if (!fs::exists(image) || !fs::exists(mask))
            throw std::runtime_error("no capture at " + captures + " (give --captures DIR with face2_albedo.jpg, face2_mask.jpg)");
        const fs::path dir = fs::temp_directory_path() / ("capture_tool." + std::to_string(getpid()));
        fs::create_directories(dir);
        std::replace(methods.begin(), methods.end(), ',', ' ');
        for (const std::string& method : split_words(methods))
            for (bool masked : {true, false}) {
                std::vector<std::string> args = {cli, "invert", image, "-o", (dir / "maps.exr").string(), "--method", method,
                                                  "--exposure", "auto"};
                if (masked) args.insert(args.end(), {"--mask", mask});
                for (const auto& e : split_words(extra)) args.push_back(e);
                const std::string err = (dir / "stderr.txt").string();
                bench::run_child(args, err);  // untimed: cache and page cache warm
                std::vector<double> wall, rss, rd, cv, inv, wr;
                Split s;
                for (int r = 0; r < repeats; ++r) {
                    const auto run = bench::run_child(args, err);
                    s = parse_summary(slurp(err));
                    if (run.status != 0 || !s.ok) throw std::runtime_error("run failed: " + slurp(err));
                    std::printf("%s %s run %d: %.2f s, peak RSS %.0f MB (read %.2f convert %.2f invert %.2f write %.2f; "
                                "other %.2f)\n",
                                method.c_str(), masked ? "mask" : "no-mask", r + 1, run.seconds, run.peak_rss_mb(), s.read,
                                s.convert, s.invert, s.write, run.seconds - s.read - s.convert - s.invert - s.write);
                    wall.push_back(run.seconds);
                    rss.push_back(run.peak_rss_mb());
                    rd.push_back(s.read);
                    cv.push_back(s.convert);
                    inv.push_back(s.invert);
                    wr.push_back(s.write);
                }
                std::printf("MEDIAN %s %s --exposure auto (gain %.4f): %.2f s, peak RSS %.0f MB; read %.2f convert %.2f "
                            "invert %.2f write %.2f\n",
                            method.c_str(), masked ? "mask" : "no-mask", s.gain, median(wall), median(rss), median(rd),
                            median(cv), median(inv), median(wr));
                std::fflush(stdout);
                if (do_closure && masked && method == "cache") {
                    closure(cli, (dir / "maps.exr").string(), dir.string());
                    print_param_medians("--exposure auto", (dir / "maps.exr").string());
                    std::vector<std::string> plain = {cli, "invert", image, "--mask", mask, "-o", (dir / "plain.exr").string(),
                                                      "--method", method, "-q"};
                    bench::run_child(plain, err);
                    print_param_medians("no exposure gain", (dir / "plain.exr").string());
                }
            }
        fs::remove_all(dir);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "capture_tool: %s\n", e.what());
        return 1;
    }
}
