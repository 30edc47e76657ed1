#pragma once
// Colour of measured spectra: what `skinspace color SPECTRA.csv` computes, kept in the library so
// tests reach it. Reads the CSV (spectra_csv.h, with its filling rule), integrates with
// ColorMatcher (5 nm CIE rule, 380-780 nm), and derives CIELAB (white of the same illuminant and
// observer) and linear sRGB (D65 matrix of srgb.h, no chromatic adaptation).
//
// Throws what read_spectra_csv, load_illuminant and load_observer throw; nothing is printed.
// Thread-safety: free functions, no shared state.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace skinspace {

struct SpectrumColor {
    std::string name;
    Eigen::Vector3d xyz;          // Y = 1 for a perfect reflector
    Eigen::Vector3d lab;          // CIELAB, white = white_xyz of SpectraColors
    Eigen::Vector3d linear_srgb;  // linear sRGB (Rec.709, D65), not clamped
};

struct SpectraColors {
    std::string path, illuminant, observer;
    Eigen::Vector3d white_xyz;
    std::vector<SpectrumColor> spectra;
    std::vector<std::string> notes;  // fill report (one line per spectrum with fills)
};

SpectraColors compute_spectra_colors(const std::string& csv_path, const std::string& illuminant = "D65",
                                     const std::string& observer = "2");

// CSV text: header "spectrum,X,Y,Z,L,a,b,r_lin,g_lin,b_lin", one row per spectrum, numbers "%.6f".
std::string format_spectra_colors_csv(const SpectraColors& colors);

}  // namespace skinspace
