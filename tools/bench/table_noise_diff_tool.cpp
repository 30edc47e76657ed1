// Compares two tables of the same config baked by different Monte Carlo code (or seeds): per
// node and wavelength z = (R_a - R_b) / sqrt(se_a^2 + se_b^2). For independent unbiased bakes
// z has mean 0 and standard deviation ~1 (a shift in the mean is a bias of one of them; a
// standard deviation above 1 means the stored errors understate the noise), and the ratio of
// the stored standard errors compares their noise per node.
// Usage: table_noise_diff_tool A.h5 B.h5
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "table/table_io.h"

using namespace skinspace;

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: table_noise_diff_tool A.h5 B.h5\n");
        return 2;
    }
    const SkinTable a = read_table(argv[1]), b = read_table(argv[2]);
    const size_t N = a.nodes(), W = a.wavelengths_nm.size();
    if (b.nodes() != N || b.wavelengths_nm != a.wavelengths_nm) {
        std::fprintf(stderr, "tables differ in grid or wavelengths\n");
        return 1;
    }
    std::printf("wavelength_nm,z_mean,z_sd,frac_abs_z_gt_3,stderr_ratio_b_over_a_median,R_diff_mean\n");
    std::vector<float> ra(W), rb(W);
    std::vector<double> sum(W), sum2(W), diff(W), over3(W);
    std::vector<std::vector<double>> ratio(W);
    for (size_t n = 0; n < N; ++n) {
        a.spectrum(n, ra.data());
        b.spectrum(n, rb.data());
        for (size_t w = 0; w < W; ++w) {
            const double sa = a.spectra_stderr[n * W + w], sb = b.spectra_stderr[n * W + w];
            const double se = std::sqrt(sa * sa + sb * sb);
            if (!(se > 0)) continue;
            const double z = (double(ra[w]) - double(rb[w])) / se;
            sum[w] += z;
            sum2[w] += z * z;
            over3[w] += std::abs(z) > 3;
            diff[w] += double(ra[w]) - double(rb[w]);
            ratio[w].push_back(sb / sa);
        }
    }
    for (size_t w = 0; w < W; ++w) {
        const double m = sum[w] / double(N), sd = std::sqrt(sum2[w] / double(N) - m * m);
        auto& r = ratio[w];
        std::nth_element(r.begin(), r.begin() + long(r.size() / 2), r.end());
        std::printf("%g,%.4f,%.4f,%.5f,%.4f,%.3g\n", a.wavelengths_nm[w], m, sd, over3[w] / double(N), r[r.size() / 2],
                    diff[w] / double(N));
    }
    return 0;
}
