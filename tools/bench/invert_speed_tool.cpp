// invert_speed_tool: seconds per call of Inverter::invert on a file of colours, the C++ side of
// tools/bench/python_invert_bench.py (which times skinspace.Table.invert on the same colours).
//   invert_speed_tool COLOURS.f32 [--method cache|flann|mlp] [--repeats 5] [--table T]
// COLOURS.f32: N x 3 float32, row-major, linear Rec.709. The inverter is made once (table,
// cache, lattice: not timed); then `repeats` calls over all N colours. Prints the median and
// every call's seconds, and the colours per second. Each call fills a new result vector, as
// Table.invert returns new arrays.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "inverse/inverter.h"

int main(int argc, char** argv) {
    using namespace skinspace;
    try {
        if (argc < 2) throw std::invalid_argument("usage: invert_speed_tool COLOURS.f32 [--method M] [--repeats R] [--table T]");
        InverterSetup setup;
        setup.method = InverseMethod::cache;
        int repeats = 5;
        for (int i = 2; i + 1 < argc; i += 2) {
            const std::string k = argv[i], v = argv[i + 1];
            if (k == "--method") setup.method = parse_inverse_method(v);
            else if (k == "--repeats") repeats = std::max(1, std::stoi(v));
            else if (k == "--table") setup.table_path = v;
            else throw std::invalid_argument("unknown option " + k);
        }
        std::ifstream f(argv[1], std::ios::binary | std::ios::ate);
        if (!f) throw std::runtime_error(std::string("cannot read ") + argv[1]);
        const size_t bytes = size_t(f.tellg());
        std::vector<float> rgb(bytes / sizeof(float));
        f.seekg(0);
        f.read(reinterpret_cast<char*>(rgb.data()), std::streamsize(rgb.size() * sizeof(float)));
        const size_t n = rgb.size() / 3;
        const auto inverter = make_inverter(setup);
        std::vector<double> t;
        for (int r = 0; r < repeats; ++r) {
            const auto t0 = std::chrono::steady_clock::now();
            std::vector<InverseResult> out(n);  // a caller's results, as Table.invert returns new arrays
            inverter->invert(rgb.data(), n, out.data());
            t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        std::vector<double> s = t;
        std::sort(s.begin(), s.end());
        std::printf("cpp %s: %zu colours, median %.4f s (%.3g colours/s); calls:", inverse_method_name(setup.method), n,
                    s[s.size() / 2], double(n) / s[s.size() / 2]);
        for (double v : t) std::printf(" %.4f", v);
        std::printf("\n");
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "invert_speed_tool: error: %s\n", e.what());
        return 1;
    }
}
