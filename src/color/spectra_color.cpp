#include "color/spectra_color.h"

#include <cstdio>

#include "color/cielab.h"
#include "color/color_matcher.h"
#include "color/spectra_csv.h"
#include "color/srgb.h"

namespace skinspace {

SpectraColors compute_spectra_colors(const std::string& csv_path, const std::string& illuminant,
                                     const std::string& observer) {
    // Illuminant and observer first: a typo in a flag should fail before a long file is read.
    const Illuminant ill = load_illuminant(illuminant);
    const Observer obs = load_observer(observer);
    const MeasuredSpectra spectra = read_spectra_csv(csv_path);
    const ColorMatcher matcher(spectra.wavelength_nm, ill, obs);

    SpectraColors out;
    out.path = csv_path;
    out.illuminant = ill.name;
    out.observer = obs.key;
    out.white_xyz = matcher.white_xyz();
    out.notes = spectra.notes;
    const Eigen::MatrixX3d xyz = matcher.xyz(spectra.rows());
    for (size_t s = 0; s < spectra.size(); ++s) {
        SpectrumColor c;
        c.name = spectra.names[s];
        c.xyz = xyz.row(Eigen::Index(s)).transpose();
        c.lab = xyz_to_lab(c.xyz, out.white_xyz);
        c.linear_srgb = xyz_to_linear_srgb(c.xyz);
        out.spectra.push_back(std::move(c));
    }
    return out;
}

std::string format_spectra_colors_csv(const SpectraColors& colors) {
    std::string text = "spectrum,X,Y,Z,L,a,b,r_lin,g_lin,b_lin\n";
    for (const SpectrumColor& c : colors.spectra) {
        text += c.name;
        // One value at a time: "%.6f" of a huge value (1e308) is 300+ characters, so a fixed
        // row buffer would cut the row and glue the next one to it.
        for (double v : {c.xyz.x(), c.xyz.y(), c.xyz.z(), c.lab.x(), c.lab.y(), c.lab.z(), c.linear_srgb.x(),
                         c.linear_srgb.y(), c.linear_srgb.z()}) {
            const int n = std::snprintf(nullptr, 0, ",%.6f", v);
            std::string cell(size_t(n) + 1, '\0');
            std::snprintf(&cell[0], cell.size(), ",%.6f", v);
            cell.resize(size_t(n));
            text += cell;
        }
        text += "\n";
    }
    return text;
}

}  // namespace skinspace
