// cache_closure_tool: issue 4 closure of the RGB-cache path on a table.
//
// usage: cache_closure_tool [TABLE=lut/default.h5] [--cache FILE=<table>.cache] [--resolution N]
//                           [--tones N=2000]
//
// Without --cache file present (or with --resolution), the cache is built in memory. Held-out
// tones: random off-grid parameters, uniform in the warped coordinates within the MODEL.md
// typical-skin ranges (seed 7), rgb = ForwardMap colour, occlusion 1. Prints
// dE00(forward(inverse(rgb)), rgb) median / p99 / max for the cache lookup alone (no
// refinement) and with refinement (targets: median <= 0.05, p99 <= 0.3), the share of colours in
// cells with unsolved corners, and the same for the tones darkened by o ~ U[0.3, 1]
// (|o_est - o| median).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>

#include "color/ciede2000.h"
#include "color/cielab.h"
#include "core/paths.h"
#include "inverse/cache_store.h"
#include "inverse/maps_csv.h"
#include "inverse/rgb_cache.h"
#include "table/table_io.h"

using namespace skinspace;

namespace {

double quantile(std::vector<double> v, double q) {
    std::sort(v.begin(), v.end());
    double pos = q * double(v.size() - 1);
    size_t i = size_t(pos);
    return i + 1 < v.size() ? v[i] + (pos - double(i)) * (v[i + 1] - v[i]) : v[i];
}

}  // namespace

int main(int argc, char** argv) try {
    std::string table = default_table_path(), cache_file;
    int resolution = 0;
    size_t n = 2000;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
            return argv[++i];
        };
        if (a == "--tones") n = std::stoul(next());
        else if (a == "--cache") cache_file = next();
        else if (a == "--resolution") resolution = std::stoi(next());
        else table = a;
    }
    if (cache_file.empty()) cache_file = cache_path_for(table);
    InverseMap inv(std::make_shared<const ForwardMap>(
        std::make_shared<const SkinTable>(read_table(table, TableReadOptions{false}))));
    const ForwardMap& f = inv.forward();
    auto t0 = std::chrono::steady_clock::now();
    RgbCache cache = [&] {
        std::string why;
        if (!resolution) {
            if (auto c = load_usable_cache(inv, cache_file, why)) return std::move(*c);
            std::printf("cache %s not used: %s\n", cache_file.c_str(), why.c_str());
        }
        RgbCacheOptions o;
        if (resolution) o.resolution = resolution;
        return RgbCache::build(inv, o);
    }();
    std::printf("table %s, cache %d^3 (%zu solved), ready in %.1f s\n", table.c_str(), cache.resolution(),
                cache.solved_points(),
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());

    const ParamArray lo = kTypicalSkinMin, hi = kTypicalSkinMax;
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U01(0.3, 1.0);
    std::vector<double> de[3], dob[3];
    size_t edge = 0, miss = 0, trusted = 0;
    for (size_t i = 0; i < n; ++i) {
        std::array<double, 5> a;
        for (int d = 0; d < 5; ++d) {
            const Axis& ax = f.table().grid.axes[d];
            double l = std::max(lo[d], ax.min), h = std::min(hi[d], ax.max);
            std::uniform_real_distribution<double> U(warp_forward(ax.warp, l), warp_forward(ax.warp, h));
            a[d] = warp_inverse(ax.warp, U(rng));
        }
        ForwardColor c = f.color(array_to_params(a));
        float q[3] = {float(c.rgb_linear[0]), float(c.rgb_linear[1]), float(c.rgb_linear[2])};
        FitVector x;
        bool e = false;
        if (!cache.lookup(q, x, &e)) ++miss;
        edge += e;
        CacheSample cs;
        cache.lookup_batch(q, 1, &cs);
        trusted += (cs.flags & kCacheTrusted) != 0;
        double o = U01(rng);
        for (int refine = 0; refine < 3; ++refine) {
            InverseResult r = cache.invert(inv, c.rgb_linear, CacheRefine(refine), true);
            de[refine].push_back(r.residual_de00);
            InverseResult ro = cache.invert(inv, o * c.rgb_linear, CacheRefine(refine), true);
            dob[refine].push_back(std::abs(ro.occlusion - o));
        }
    }
    std::printf("%zu typical tones, occlusion 1: %zu misses (FLANN fallback), %zu in cells with unsolved corners, "
                "%zu in trusted cells\n", n, miss, edge, trusted);
    const char* names[3] = {"never", "untrusted", "always"};
    for (int refine = 0; refine < 3; ++refine)
        std::printf("  refine %-10s closure dE00 median %.4f  p99 %.4f  max %.4f | o ~ U[0.3,1]: median |o_est - o| %.4f\n",
                    names[refine], quantile(de[refine], 0.5),
                    quantile(de[refine], 0.99), quantile(de[refine], 1.0), quantile(dob[refine], 0.5));
    return 0;
} catch (const std::exception& e) {
    std::fprintf(stderr, "cache_closure_tool: error: %s\n", e.what());
    return 1;
}
