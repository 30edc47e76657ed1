#pragma once
// Two yardsticks for how well a model reproduces measured skin (issue 14):
//
// NIR band ratio: for a measured spectrum m and a model spectrum r on m's grid, the median over
// the measured bands in [lo_nm, hi_nm] of r_i / m_i (bands with m_i <= 0 are skipped). 1 = the
// model's level there is right; 1.18 = 18 % too bright. Reported for 850-950 nm (water and
// lipid region, where issue 14 found the model 18-22 % too bright) and 750-850 nm. NaN when no
// measured band lies in the range (e.g. a 400-700 nm set).
//
// "Mean measured spectrum" baseline: the trivial answer to RGB -> spectrum. The mean of a set of
// measured spectra on the table grid, scaled per target by Y_target / Y_mean (D65, CIE 1931
// 2-degree), so its D65 luminance is the target's. A model that does not beat it has learnt
// nothing beyond brightness. It must be fitted on spectra other than the ones it is compared
// with; the callers name the set(s) it came from.
// Mean on the table grid: at each table wavelength, the mean over the spectra whose measured
// range [first measured band, last measured band] covers it, each read by linear interpolation
// of its (filled) values. Table wavelengths no spectrum covers take the nearest covered value
// (held flat); `held_nm` lists them.
//
// Thread-safety: pure functions. Throws std::invalid_argument for empty inputs (message names
// what is missing).
#include <string>
#include <vector>

#include "color/spectra_csv.h"

namespace skinspace {

constexpr double kNirBandLoNm = 850.0, kNirBandHiNm = 950.0;  // issue 14's NIR band
constexpr double kRedEdgeLoNm = 750.0, kRedEdgeHiNm = 850.0;  // and the band below it

// Median of model[i] / measured[i] over the i with use[i], lo_nm <= wavelength_nm[i] <= hi_nm
// and measured[i] > 0. All vectors have wavelength_nm.size() entries (std::invalid_argument
// otherwise). NaN when no band qualifies.
double band_ratio(const std::vector<double>& wavelength_nm, const std::vector<double>& measured,
                  const std::vector<double>& model, const std::vector<bool>& use, double lo_nm, double hi_nm);

struct MeanSpectrum {
    std::vector<double> wavelength_nm;   // the grid asked for
    std::vector<double> reflectance;     // mean on that grid
    size_t spectra = 0;                  // how many spectra entered
    std::vector<std::string> sources;    // labels of the sets it came from
    std::vector<double> held_nm;         // grid wavelengths no spectrum covered (held flat)
};

// Mean over every spectrum of every set in `sets` (labels: one per set, for `sources`); the
// `exclude` spectra (pairs set index, spectrum index) are left out (leave-one-out use).
MeanSpectrum mean_measured_spectrum(const std::vector<const MeasuredSpectra*>& sets,
                                    const std::vector<std::string>& labels,
                                    const std::vector<double>& grid_nm,
                                    const std::vector<std::pair<size_t, size_t>>& exclude = {});

// The D65 luminance Y of `mean` (Y = 1 for a perfect reflector) on its own grid.
double mean_spectrum_y_d65(const MeanSpectrum& mean);

}  // namespace skinspace
