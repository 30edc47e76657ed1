#pragma once
// The hand-made measured set of the report tests, written as a CSV in the measured layout:
//   "node"  the spectrum of one table node, on the table's own grid (380-1000 nm);
//   "half"  half another node's spectrum, measured only 400-700 nm every 10 nm, 540 nm missing;
//   "blue"  a blue patch (5 % with a 60 % band at 440-480 nm), far outside the skin gamut.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "independent_colorimetry.h"
#include "table/skin_table.h"

namespace skinspace::testing {

struct HandCase {
    struct Spectrum {
        std::string name;
        std::vector<double> wl, r;  // the measured points only
    };
    std::string path;
    size_t node = 0;
    std::vector<Spectrum> spectra;
};

inline HandCase make_hand_case(const SkinTable& t, const std::string& path) {
    HandCase c;
    c.path = path;
    // The middle node of every axis: its colour lies inside the gamut, not on its surface,
    // so the node's PCA-compressed spectrum (a few tenths of a dE00 from the node colour) is
    // inside too, not only for a lucky draw of this tiny table's Monte Carlo noise. (The
    // earlier choice, nodes / 2 + 7, sat at the thickness maximum and the blood and eumelanin
    // minima, on the surface, and was inside or not depending on the random stream.)
    c.node = 0;
    for (const auto& axis : t.grid.axes) {
        const size_t n = axis.values().size();
        c.node = c.node * n + n / 2;
    }
    const size_t other = t.nodes() / 3;
    std::vector<float> a(t.wavelengths()), b(t.wavelengths());
    t.spectrum(c.node, a.data());
    t.spectrum(other, b.data());
    HandCase::Spectrum node{"node", {}, {}}, half{"half", {}, {}}, blue{"blue", {}, {}};
    std::vector<double> grid;  // union: table grid + 10 nm in 400-700
    for (double w : t.wavelengths_nm) grid.push_back(w);
    for (int w = 400; w <= 700; w += 10) grid.push_back(w);
    std::sort(grid.begin(), grid.end());
    grid.erase(std::unique(grid.begin(), grid.end()), grid.end());
    std::ofstream f(path);
    f << "# hand-made report test case\nwavelength_nm,node,half,blue\n";
    const std::vector<double> bwl(b.begin(), b.end());
    for (double w : grid) {
        char buf[256];
        f << w << ",";
        bool on_table = false;
        for (size_t i = 0; i < t.wavelengths(); ++i)
            if (t.wavelengths_nm[i] == w) {
                std::snprintf(buf, sizeof buf, "%.17g", double(a[i]));
                f << buf;
                node.wl.push_back(w);
                node.r.push_back(std::stod(buf));
                on_table = true;
            }
        f << ",";
        const bool tens = int(w) % 10 == 0 && w >= 400 && w <= 700 && w != 540;
        if (tens) {
            std::snprintf(buf, sizeof buf, "%.17g",
                          0.5 * IndependentColorimetry::at(t.wavelengths_nm, std::vector<double>(b.begin(), b.end()), w));
            f << buf;
            half.wl.push_back(w);
            half.r.push_back(std::stod(buf));
        }
        f << ",";
        if (on_table || tens) {
            const double v = (w >= 440 && w <= 480) ? 0.6 : 0.05;
            f << v;
            blue.wl.push_back(w);
            blue.r.push_back(v);
        }
        f << "\n";
    }
    c.spectra = {node, half, blue};
    return c;
}

}  // namespace skinspace::testing
