// report_time_tool: wall time of `skinspace report gamut|similarity|metamerism` on N measured
// spectra (default 1000), median of R runs, for the issue's "<= 60 s for the default table and
// 1000 measured spectra".
//
//   report_time_tool [--table T] [--spectra 1000] [--runs 3] [--keep DIR]
//
// The N spectra are made at run time in a temp dir: half on the Vrhel grid (400-700 nm, 10 nm),
// half on the HySpex grid (415-950 nm, ~3.6 nm), each a random measured spectrum of
// ../shared/data/measured times a smooth random factor (scale 0.8-1.2, tilt +-10 % across the
// range), seed 1. Without ../shared, tones of the table itself (random parameters, forward map)
// on both grids take their place. The CLI is <this tool's dir>/../../skinspace or $SKINSPACE_CLI.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "color/spectra_csv.h"
#include "core/paths.h"
#include "report/report_inputs.h"
#include "report/spectral_metrics.h"

namespace fs = std::filesystem;
using namespace skinspace;

namespace {

struct Source {
    std::vector<double> wl;
    std::vector<std::vector<double>> spectra;
};

Source simulated(const ReportTable& t, const std::vector<double>& wl, size_t n, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> U(0, 1);
    Source s{wl, {}};
    const LinearResampler resample(t.table->wavelengths_nm, wl);
    for (size_t i = 0; i < n; ++i) {
        SkinParams p;
        const ParamArray& lo = kTypicalSkinMin;
    const ParamArray& hi = kTypicalSkinMax;
    p.melanin = std::pow(std::cbrt(lo[0]) + U(rng) * (std::cbrt(hi[0]) - std::cbrt(lo[0])), 3);
        p.blood = std::pow(std::pow(lo[2], 0.25) + U(rng) * (std::pow(hi[2], 0.25) - std::pow(lo[2], 0.25)), 4);
        p.thickness_um = lo[4] + (hi[4] - lo[4]) * U(rng);
        s.spectra.push_back(resample.apply(t.forward->spectrum(p)));
    }
    return s;
}

void write_set(const std::string& path, const Source& src, size_t n, std::mt19937_64& rng) {
    std::uniform_real_distribution<double> U(0, 1);
    std::vector<std::vector<double>> out;
    for (size_t i = 0; i < n; ++i) {
        const auto& base = src.spectra[size_t(U(rng) * double(src.spectra.size())) % src.spectra.size()];
        const double scale = 0.8 + 0.4 * U(rng), tilt = 0.2 * (U(rng) - 0.5);
        std::vector<double> v(base.size());
        for (size_t k = 0; k < base.size(); ++k) {
            const double x = (src.wl[k] - src.wl.front()) / (src.wl.back() - src.wl.front()) - 0.5;
            v[k] = std::clamp(base[k] * scale * (1 + tilt * x), 0.0, 1.0);
        }
        out.push_back(v);
    }
    std::ofstream f(path);
    f << "wavelength_nm";
    for (size_t i = 0; i < n; ++i) f << ",s" << i;
    f << "\n";
    char buf[32];
    for (size_t k = 0; k < src.wl.size(); ++k) {
        f << src.wl[k];
        for (size_t i = 0; i < n; ++i) {
            std::snprintf(buf, sizeof buf, ",%.5f", out[i][k]);
            f << buf;
        }
        f << "\n";
    }
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

}  // namespace

int main(int argc, char** argv) {
    try {
        std::string table_path, keep;
        size_t n = 1000;
        int runs = 3;
        for (int i = 1; i < argc; ++i) {
            const std::string a = argv[i];
            auto next = [&]() -> std::string {
                if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
                return argv[++i];
            };
            if (a == "--table") table_path = next();
            else if (a == "--spectra") n = std::stoul(next());
            else if (a == "--runs") runs = std::stoi(next());
            else if (a == "--keep") keep = next();
            else throw std::invalid_argument("unknown option " + a + " (use --table, --spectra, --runs, --keep)");
        }
        std::string cli = fs::canonical("/proc/self/exe").parent_path().parent_path().parent_path() / "skinspace";
        if (const char* env = std::getenv("SKINSPACE_CLI")) cli = env;
        const fs::path dir = keep.empty() ? fs::temp_directory_path() / ("report_time_" + std::to_string(::getpid()))
                                          : fs::path(keep);
        fs::create_directories(dir);
        std::mt19937_64 rng(1);
        const std::string shared = std::string(SKINSPACE_SOURCE_DIR) + "/../shared/data/measured/";
        std::vector<Source> sources;
        std::string origin;
        if (fs::exists(shared + "iset_vrhel_skin.csv") && fs::exists(shared + "iset_hyspex_faces_cheek.csv")) {
            for (const char* f : {"iset_vrhel_skin.csv", "iset_hyspex_faces_cheek.csv"}) {
                const MeasuredSpectra m = read_spectra_csv(shared + f);
                sources.push_back({m.wavelength_nm, m.values});
            }
            origin = "perturbed copies of ../shared/data/measured";
        } else {
            const ReportTable t = load_report_table(table_path);
            std::vector<double> vr, hs;
            for (double w = 400; w <= 700; w += 10) vr.push_back(w);
            for (double w = 415; w <= 950; w += 3.6) hs.push_back(std::round(w));
            sources.push_back(simulated(t, vr, 26, rng));
            sources.push_back(simulated(t, hs, 69, rng));
            origin = "simulated table tones (../shared/data/measured not found)";
        }
        const std::string a = (dir / "set_a.csv").string(), b = (dir / "set_b.csv").string();
        write_set(a, sources[0], n / 2, rng);
        write_set(b, sources[1], n - n / 2, rng);
        std::printf("report_time_tool: %zu spectra (%s), table %s, %d runs each\n", n, origin.c_str(),
                    table_path.empty() ? "lut/default.h5" : table_path.c_str(), runs);
        std::printf("%-11s %12s %12s %12s\n", "kind", "median_s", "compute_s", "max_s");
        int worst_rc = 0;
        for (const std::string kind : {"gamut", "similarity", "metamerism"}) {
            std::vector<double> wall, compute;
            for (int r = 0; r < runs; ++r) {
                const std::string html = (dir / (kind + ".html")).string();
                std::string cmd = "'" + cli + "' report " + kind + (table_path.empty() ? "" : " --table '" + table_path + "'") +
                                  " --spectra '" + a + "' '" + b + "' -o '" + html + "' > /dev/null 2> '" +
                                  (dir / "stderr.txt").string() + "'";
                const auto t0 = std::chrono::steady_clock::now();
                const int rc = std::system(cmd.c_str());
                wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
                if (rc != 0) {
                    std::fprintf(stderr, "report_time_tool: %s failed, see %s\n", kind.c_str(), (dir / "stderr.txt").c_str());
                    worst_rc = 1;
                    break;
                }
                std::ifstream jf((dir / (kind + ".json")).string());
                compute.push_back(nlohmann::json::parse(jf)["timing_s"]["compute"].get<double>());
            }
            if (compute.empty()) continue;
            std::printf("%-11s %12.2f %12.2f %12.2f\n", kind.c_str(), median(wall), median(compute),
                        *std::max_element(wall.begin(), wall.end()));
        }
        if (keep.empty()) fs::remove_all(dir);
        return worst_rc;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "report_time_tool: error: %s\n", e.what());
        return 1;
    }
}
