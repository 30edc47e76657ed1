#pragma once
// The total line of a batch (several inputs or a tile pattern in one call) of invert,
// reconstruct or edit. One summary per tile is printed by the command; this adds the sum.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "image/texture_invert.h"

namespace skinspace::cli {

struct BatchTotals {
    uint64_t pixels = 0, inverted = 0, in_gamut = 0, non_finite = 0, non_positive = 0;
    double worst_median_de00 = 0, worst_p99_de00 = 0;  // residuals do not add: the worst tile
    void add(const TextureInvertSummary& s) {
        pixels += s.pixels;
        inverted += s.inverted;
        in_gamut += s.in_gamut;
        non_finite += s.non_finite;
        non_positive += s.non_positive;
        worst_median_de00 = std::max(worst_median_de00, s.residual_median_de00);
        worst_p99_de00 = std::max(worst_p99_de00, s.residual_p99_de00);
    }
};

inline void print_batch_total(const BatchTotals& t, size_t files, double seconds) {
    std::fprintf(stderr,
                 "skinspace: total: %zu files, inverted %llu of %llu pixels, %llu in gamut, worst tile residual dE00 "
                 "median %.3f p99 %.3f; bad input pixels: %llu non-finite, %llu zero or negative; %.2f s (table and "
                 "cache loaded once)\n",
                 files, (unsigned long long)t.inverted, (unsigned long long)t.pixels, (unsigned long long)t.in_gamut,
                 t.worst_median_de00, t.worst_p99_de00, (unsigned long long)t.non_finite,
                 (unsigned long long)t.non_positive, seconds);
}

inline std::string stem_of(const std::string& path) { return std::filesystem::path(path).stem().string(); }

}  // namespace skinspace::cli
