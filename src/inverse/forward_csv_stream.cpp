#include "inverse/forward_csv_stream.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "core/atomic_file.h"

namespace skinspace {
namespace {

// Rows [b, e) of `in` as a ParamsCsv of their own (forward_csv formats whole tables).
ParamsCsv slice(const ParamsCsv& in, size_t b, size_t e) {
    ParamsCsv s;
    s.table.path = in.table.path;
    s.table.names = in.table.names;
    s.table.x.assign(in.table.x.begin() + long(b), in.table.x.begin() + long(e));
    for (const auto& c : in.table.columns) s.table.columns.emplace_back(c.begin() + long(b), c.begin() + long(e));
    s.params.assign(in.params.begin() + long(b), in.params.begin() + long(e));
    s.occlusion.assign(in.occlusion.begin() + long(b), in.occlusion.begin() + long(e));
    s.has_occlusion = in.has_occlusion;
    return s;
}

}  // namespace

void write_forward_csv(const ParamsCsv& in, const std::vector<double>& wavelengths_nm, const Eigen::Vector3d& white_xyz,
                       bool spectra, const ForwardRows& rows, const std::string& output) {
    write_atomically(output, [&](const std::string& tmp) {
        FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f) throw std::runtime_error("cannot write '" + output + "': " + std::strerror(errno));
        bool ok = true;
        const size_t n = in.params.size(), w = wavelengths_nm.size();
        std::vector<ForwardColor> colors;
        std::vector<float> refl;
        for (size_t b = 0; ok && (b < n || b == 0); b += kForwardCsvRows) {
            const size_t e = std::min(n, b + kForwardCsvRows);
            colors.assign(e - b, ForwardColor{});
            refl.assign(spectra ? (e - b) * w : 0, 0.0f);
            if (e > b) rows(b, e, colors.data(), spectra ? refl.data() : nullptr);
            std::string text = forward_csv(slice(in, b, e), colors, wavelengths_nm, spectra ? &refl : nullptr, white_xyz);
            if (b > 0) text.erase(0, text.find('\n') + 1);  // the header once
            ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
            if (n == 0) break;
        }
        const int err = errno;
        if (std::fclose(f) != 0 || !ok)
            throw std::runtime_error("cannot write '" + output + "': " + std::strerror(err) + " (disk full?)");
    });
}

void write_forward_csv(const ForwardMap& forward, const ParamsCsv& in, bool spectra, const std::string& output) {
    write_forward_csv(
        in, forward.table().wavelengths_nm, forward.white_xyz(), spectra,
        [&](size_t b, size_t e, ForwardColor* colors, float* refl) {
            forward.colors(in.params.data() + b, e - b, colors);
            if (refl) forward.spectra(in.params.data() + b, e - b, refl);
        },
        output);
}

}  // namespace skinspace
