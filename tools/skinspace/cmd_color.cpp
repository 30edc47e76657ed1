// `skinspace color SPECTRA.csv`: CIE XYZ, CIELAB and linear sRGB of measured reflectance spectra.
// Thin: parses arguments, calls compute_spectra_colors (src/color/spectra_color.h), prints.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "color/spectra_color.h"
#include "cli_errors.h"
#include "commands.h"

namespace skinspace::cli {
namespace {

struct ColorOptions {
    std::string spectra_path;
    std::string illuminant = "D65";
    std::string observer = "2";
};

constexpr const char* kDescription = R"(CIE XYZ, CIELAB and linear sRGB of reflectance spectra.

Input: CSV, first column wavelength_nm (strictly increasing), one column per spectrum
(reflectance 0-1), optional '#' comment lines, empty cell = not measured. Any grid works.
Colour uses 380-780 nm (CIE 5 nm summation, spectrum linearly interpolated; normalised so a
perfect reflector has Y = 1).
Missing bands: interpolated linearly between measured neighbours; before the first / after the
last measured band (and out to 380 / 780 nm) held at the nearest measured value. Each fill is
reported on stderr. A spectrum with no measured band in 380-780 nm, or < 2 measured values, is
an error.
Output (stdout): spectrum,X,Y,Z,L,a,b,r_lin,g_lin,b_lin, one row per spectrum. L,a,b use the
white of the chosen illuminant and observer; r_lin,g_lin,b_lin are linear sRGB (Rec.709, D65
matrix, no chromatic adaptation). On any error nothing is written to stdout.)";

void run(const ColorOptions& o) {
    check_illuminant_names({o.illuminant}, "--illuminant");  // a usage error before the file is read
    // Everything is computed before anything is printed, so a failure leaves stdout empty.
    const SpectraColors colors = compute_spectra_colors(o.spectra_path, o.illuminant, o.observer);
    const std::string csv = format_spectra_colors_csv(colors);
    for (const std::string& note : colors.notes) std::fprintf(stderr, "note: %s\n", note.c_str());
    std::fwrite(csv.data(), 1, csv.size(), stdout);
    std::fflush(stdout);
}

}  // namespace

void add_color_command(CLI::App& app) {
    auto opts = std::make_shared<ColorOptions>();
    CLI::App* sub = app.add_subcommand("color", "CIE XYZ / CIELAB / linear sRGB of spectra in a CSV");
    sub->description(kDescription);
    sub->add_option("spectra", opts->spectra_path, "CSV of spectra (see above)")->required();
    sub->add_option("--illuminant", opts->illuminant,
                    "CIE illuminant: D65, D50, A, FL2, FL7, FL11, LED-B1..LED-B5, LED-V1")
        ->capture_default_str();
    sub->add_option("--observer", opts->observer,
                    "CIE observer: 2 (1931 2-degree) or 10 (1964 10-degree)")
        ->check(CLI::IsMember({"2", "10"}))
        ->capture_default_str();
    sub->callback([opts] { run(*opts); });
}

}  // namespace skinspace::cli
