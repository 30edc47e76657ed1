#pragma once
// CIE illuminants (relative spectral power), read from config/data/cie_illuminants.csv:
// 380-780 nm at 5 nm, columns D65, D50, A, FL2, FL7, FL11, LED-B1..LED-B5, LED-V1 (CIE 15:2004,
// CIE 015:2018; see config/data/SOURCES.md). Relative units: only the shape matters, because
// every use (ColorMatcher) normalises to Y = 1 for a perfect reflector.
//
// Names are the column names, matched case-insensitively ("d65" works). Throws
// std::invalid_argument for an unknown name (listing the valid ones) and std::runtime_error
// "path:line:col: ..." for a missing or malformed data file.
// Thread-safety: free functions with no shared state; an Illuminant is an immutable value.
#include <string>
#include <vector>

namespace skinspace {

struct Illuminant {
    std::string name;                    // as in the file header, e.g. "D65", "LED-B1"
    std::vector<double> wavelength_nm;   // 380..780 step 5
    std::vector<double> relative_power;  // same size

    // Relative power at a wavelength: linear between table rows (CIE 15 recommends linear
    // interpolation of the 5 nm tables), 0 outside the tabulated range.
    double at(double wavelength_nm) const;
};

// Names available in the data file, in file order.
std::vector<std::string> illuminant_names(const std::string& data_dir = "");

// Loads an illuminant by name from data_dir (default: config_dir() + "/data").
Illuminant load_illuminant(const std::string& name, const std::string& data_dir = "");

}  // namespace skinspace
