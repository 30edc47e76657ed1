#include "color/spectra_csv.h"
#include "core/format.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "color/color_matcher.h"
#include "core/csv_table.h"

namespace skinspace {
namespace {

// Fills one column in place and returns the human-readable fill notes (without the prefix).
std::vector<std::string> fill_spectrum(const CsvTable& t, size_t s, std::vector<double>& v,
                                       std::vector<bool>& measured) {
    const std::vector<double>& x = t.x;
    const size_t n = x.size();
    const int column = int(s) + 2;
    const std::string& name = t.names[s + 1];
    const std::string where = t.path + ":" + std::to_string(t.header_line) + ":" +
                              std::to_string(column) + ": spectrum '" + name + "' (column " +
                              std::to_string(column) + ")";
    measured.assign(n, false);
    size_t count = 0, first = n, last = 0;
    bool inside = false;
    for (size_t i = 0; i < n; ++i) {
        if (std::isnan(v[i])) continue;
        measured[i] = true;
        ++count;
        if (first == n) first = i;
        last = i;
        if (x[i] >= kColorMinNm && x[i] <= kColorMaxNm) inside = true;
    }
    if (count < 2)
        throw std::runtime_error(where + " has " + std::to_string(count) +
                                 " measured value(s); at least 2 are needed (fill the column or "
                                 "remove it)");
    if (!inside)
        throw std::runtime_error(where + " has no measured value inside " + format_number(kColorMinNm) +
                                 "-" + format_number(kColorMaxNm) + " nm (measured " + format_number(x[first]) + "-" +
                                 format_number(x[last]) + " nm); colour needs at least one");

    std::vector<std::string> notes;
    if (x[first] > kColorMinNm)
        notes.push_back(format_number(kColorMinNm) + "-" + format_number(x[first]) + " nm held at the " +
                        format_number(x[first]) + " nm value");
    for (size_t i = 0; i < first; ++i) v[i] = v[first];
    for (size_t i = last + 1; i < n; ++i) v[i] = v[last];
    for (size_t i = first + 1; i < last;) {
        if (measured[i]) {
            ++i;
            continue;
        }
        size_t j = i;
        while (!measured[j]) ++j;  // terminates: measured[last] is true
        const size_t lo = i - 1, hi = j;
        for (size_t k = i; k < j; ++k) {
            const double t_k = (x[k] - x[lo]) / (x[hi] - x[lo]);
            v[k] = v[lo] + t_k * (v[hi] - v[lo]);
        }
        std::string note = format_number(x[i]) + "-" + format_number(x[j - 1]) + " nm interpolated between " +
                           format_number(x[lo]) + " and " + format_number(x[hi]) + " nm";
        if (x[j - 1] < kColorMinNm || x[i] > kColorMaxNm) note += " (no effect on colour)";
        notes.push_back(note);
        i = j;
    }
    if (x[last] < kColorMaxNm)
        notes.push_back(format_number(x[last]) + "-" + format_number(kColorMaxNm) + " nm held at the " + format_number(x[last]) +
                        " nm value");
    return notes;
}

}  // namespace

Eigen::MatrixXd MeasuredSpectra::rows() const {
    Eigen::MatrixXd m(Eigen::Index(values.size()), Eigen::Index(wavelength_nm.size()));
    for (size_t s = 0; s < values.size(); ++s)
        for (size_t i = 0; i < wavelength_nm.size(); ++i)
            m(Eigen::Index(s), Eigen::Index(i)) = values[s][i];
    return m;
}

MeasuredSpectra read_spectra_csv(const std::string& path) {
    CsvReadOptions options;
    options.allow_empty_cells = true;
    options.require_increasing_x = true;
    const CsvTable t = read_csv_table(path, options);

    MeasuredSpectra out;
    out.path = path;
    out.wavelength_nm = t.x;
    out.names.assign(t.names.begin() + 1, t.names.end());
    out.values = t.columns;
    out.measured.resize(out.names.size());
    for (size_t s = 0; s < out.names.size(); ++s) {
        std::vector<std::string> notes = fill_spectrum(t, s, out.values[s], out.measured[s]);
        // Reflectance is 0-1: values outside are used as given but said (percent, or a
        // calibration off by a factor, are the usual causes).
        size_t outside = 0;
        double lo = 0, hi = 1;
        for (size_t i = 0; i < out.values[s].size(); ++i) {
            const double v = out.values[s][i];
            if (!out.measured[s][i] || (v >= 0 && v <= 1)) continue;
            ++outside;
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        if (outside > 0)
            notes.push_back("warning: " + std::to_string(outside) + " reflectance value(s) outside [0, 1] (range " +
                            format_number(lo) + " .. " + format_number(hi) +
                            "); used as given: reflectance is a fraction, not percent");
        if (notes.empty()) continue;
        std::string line = path + ": spectrum '" + out.names[s] + "' (column " +
                           std::to_string(s + 2) + "): ";
        for (size_t k = 0; k < notes.size(); ++k) line += (k ? "; " : "") + notes[k];
        out.notes.push_back(line);
    }
    return out;
}

}  // namespace skinspace
