#pragma once
// ColorMatcher: spectral reflectance -> CIE XYZ under one illuminant and observer, for
// reflectances sampled on one fixed wavelength grid. All the integration is precomputed into a
// weight matrix W (n_samples x 3), so XYZ of a spectrum is a dot product and a batch of spectra
// is one matrix product (Eigen, multi-threaded if Eigen is).
//
// Colour range: 380-780 nm (kColorMinNm..kColorMaxNm). The spectral grid may be anything
// strictly increasing (the model's 380-1000 nm at 2 nm, 5 or 10 nm tables, the ~3.6 nm grid of
// a hyperspectral camera, partial ranges such as 400-700 nm).
//
// Integration rule (IntegrationRule::cie_5nm, the default): the CIE 15 5-nm summation
//     XYZ = k * sum_{lambda = 380, 385, ..., 780} R(lambda) S(lambda) cmf(lambda),
//     k   = 1 / sum S(lambda) ybar(lambda)
// with S the illuminant at its own tabulated 5 nm points (never interpolated) and cmf the 1 nm
// CIE table at those points. R(lambda) is the reflectance read off the grid by linear
// interpolation between the two neighbouring samples; where lambda lies before the first
// (after the last) sample it is held at the first (last) sample's value; extrapolation_note()
// says when that happens. Consequences:
//   * a grid that contains the 5 nm points (5 nm, 1 nm, 2.5 nm ...) gives the exact CIE sum;
//   * samples that do not neighbour any 5 nm point in 380-780 get weight 0 (on the model's
//     2 nm grid: everything beyond 780 nm); a sample just outside 380-780 still contributes
//     when the grid has no sample at 380 or 780, through the interpolation;
//   * the white (perfect reflector) is the same for every grid: D65/2-degree
//     (0.950430, 1, 1.088801), within 4e-5 of the CIE 15 value (0.95047, 1, 1.08883).
// IntegrationRule::resample_1nm is the alternative: R linearly interpolated (same end hold) to
// every 1 nm point of 380-780, S linearly interpolated to 1 nm, summed with the 1 nm cmf. It
// resolves spectral detail finer than 5 nm but its white differs from the CIE table by up to
// 2.2e-4 (D65/2-degree Z = 1.088610), which is why it is not the default. Both rules normalise
// with the realised sum, so a perfect reflector has Y = 1 to rounding (~1e-16) on any grid.
//
// Reflectances are not checked: a NaN sample with non-zero weight gives NaN XYZ (read_spectra_csv
// fills gaps before they get here).
// Thread-safety: immutable after construction; all const methods are safe for concurrent use.
// Throws: the constructor throws std::invalid_argument when the grid is empty, not strictly
// increasing, not finite, or has no sample inside 380-780 nm; xyz() throws
// std::invalid_argument when the spectrum length differs from the grid size.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "color/illuminant.h"
#include "color/observer.h"

namespace skinspace {

constexpr double kColorMinNm = 380.0;  // CIE 15 colorimetric range used for every colour
constexpr double kColorMaxNm = 780.0;

enum class IntegrationRule {
    cie_5nm,       // default, see above
    resample_1nm,  // linear resampling to 1 nm, see above
};

class ColorMatcher {
public:
    ColorMatcher(std::vector<double> wavelength_nm, const Illuminant& illuminant,
                 const Observer& observer, IntegrationRule rule = IntegrationRule::cie_5nm);
    // Loads illuminant and observer by name from config/data (see illuminant.h, observer.h).
    explicit ColorMatcher(std::vector<double> wavelength_nm, const std::string& illuminant = "D65",
                          const std::string& observer = "2",
                          IntegrationRule rule = IntegrationRule::cie_5nm);

    // XYZ (Y = 1 for a perfect reflector) of one spectrum with wavelength_nm().size() values.
    Eigen::Vector3d xyz(const std::vector<double>& reflectance) const;
    Eigen::Vector3d xyz(const double* reflectance, size_t n) const;
    // Batch: one spectrum per row (rows x n_samples) -> rows x 3. Float variant uses float
    // weights (relative error ~1e-7, fine for tables stored as float).
    Eigen::MatrixX3d xyz(const Eigen::Ref<const Eigen::MatrixXd>& spectra_rows) const;
    Eigen::MatrixX3f xyz(const Eigen::Ref<const Eigen::MatrixXf>& spectra_rows) const;

    // XYZ of the perfect reflector (R = 1) under this illuminant and observer; Y = 1. This is
    // the white to use for CIELAB.
    const Eigen::Vector3d& white_xyz() const { return m_white_xyz; }
    // The n_samples x 3 weights: xyz = W^T R.
    const Eigen::MatrixX3d& weights() const { return m_weights; }
    const std::vector<double>& wavelength_nm() const { return m_wavelength_nm; }
    const std::string& illuminant_name() const { return m_illuminant_name; }
    const std::string& observer_key() const { return m_observer_key; }
    IntegrationRule rule() const { return m_rule; }
    // Empty when the grid spans 380-780 nm; otherwise e.g. "380-415 nm held at the 415 nm value".
    const std::string& extrapolation_note() const { return m_extrapolation_note; }

private:
    std::vector<double> m_wavelength_nm;
    Eigen::MatrixX3d m_weights;
    Eigen::MatrixX3f m_weights_f;
    Eigen::Vector3d m_white_xyz;
    std::string m_illuminant_name, m_observer_key, m_extrapolation_note;
    IntegrationRule m_rule;
};

}  // namespace skinspace
