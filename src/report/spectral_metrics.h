#pragma once
// Spectral and colorimetric similarity measures used by the reports (report/*.h). Everything
// here works on two spectra sampled at the same wavelengths, over a chosen subset of them
// (the bands a measurement actually has inside a range); no resampling happens here.
//
// For a measured spectrum m and a model spectrum r over the n selected bands i:
//   RMS           sqrt( sum_i (m_i - r_i)^2 / n )                       reflectance units
//   GFC           | sum_i m_i r_i | / ( sqrt(sum_i m_i^2) sqrt(sum_i r_i^2) )
//                 goodness-of-fit coefficient, 0..1, 1 = same shape up to a scale factor.
//                 J. Romero, A. Garcia-Beltran, J. Hernandez-Andres, "Linear bases for
//                 representation of natural and artificial illuminants", JOSA A 14(5):1007-1014
//                 (1997), doi:10.1364/JOSAA.14.001007; J. Hernandez-Andres, J. Romero, R. L. Lee,
//                 "Colorimetric and spectroradiometric characteristics of narrow-field-of-view
//                 clear skylight in Granada, Spain", JOSA A 18(2):412-420 (2001),
//                 doi:10.1364/JOSAA.18.000412 (GFC >= 0.999 "good", >= 0.9999 "excellent").
//   spectral angle  arccos( sum_i m_i r_i / (|m| |r|) ) in degrees, 0 = same shape (the
//                 spectral angle mapper, F. A. Kruse et al., Remote Sens. Environ. 44:145-163
//                 (1993), doi:10.1016/0034-4257(93)90013-N). For non-negative spectra
//                 angle = arccos(GFC).
// Sums are plain sums over the selected samples (no wavelength weighting), so on a
// non-uniform grid the denser part counts more; the reports always compare on the measured
// grid, which is what the instrument resolved.
// Edge cases: n = 0 gives NaN for all three; a zero spectrum (|m| or |r| = 0) gives GFC NaN
// and angle NaN (no shape), RMS stays defined.
//
// Special metamerism index for a change in illuminant (CIE 15:2004 Colorimetry, the
// recommendation "special metamerism index: change in illuminant"; ISO 3664:2009 rates D50
// simulators with the same construction through CIE 51): two specimens that match under a
// reference illuminant (here D65) are compared under a test illuminant t. The variant used
// throughout skinspace:
//   * tristimulus values XYZ_{1,r}, XYZ_{2,r} under the reference and XYZ_{1,t}, XYZ_{2,t}
//     under the test illuminant (CIE 1931 2-degree, Y = 1 for the perfect reflector);
//   * the CIE multiplicative correction for a pair that is not an exact match under the
//     reference: X'_{2,t} = X_{2,t} X_{1,r} / X_{2,r} (same for Y and Z);
//   * M_t = CIEDE2000( L*a*b*(XYZ_{1,t}), L*a*b*(XYZ'_{2,t}) ), CIELAB relative to the white of
//     the test illuminant.
// CIE 15 states the index with CIELAB dE*ab; we use dE00 (CIE 142-2001) like every other
// difference in skinspace, and also report the uncorrected dE00 under the test illuminant.
// A reference component <= 0 cannot be corrected: that component is left uncorrected.
//
// Thread-safety: pure functions. Nothing throws except where noted.
#include <Eigen/Core>
#include <vector>

namespace skinspace {

struct SpectralMetrics {
    double rms = 0;        // reflectance
    double gfc = 0;        // 0..1
    double angle_deg = 0;  // 0..90 for non-negative spectra
    size_t bands = 0;      // samples compared
};

// Metrics over the samples i with use[i] true (use.size() == m.size() == r.size(); throws
// std::invalid_argument otherwise).
SpectralMetrics spectral_metrics(const std::vector<double>& measured, const std::vector<double>& model,
                                 const std::vector<bool>& use);

// M_t as defined above. white_test: the perfect reflector's XYZ under the test illuminant.
double special_metamerism_index(const Eigen::Vector3d& xyz1_ref, const Eigen::Vector3d& xyz2_ref,
                                const Eigen::Vector3d& xyz1_test, const Eigen::Vector3d& xyz2_test,
                                const Eigen::Vector3d& white_test);

// Linear interpolation of a spectrum on grid `from_nm` (strictly increasing) at the
// wavelengths `at_nm`, all of which must lie inside [from_nm.front(), from_nm.back()]
// (std::invalid_argument otherwise, naming the wavelength and the range). Precomputed, so a
// batch of spectra on the same grids is resampled with one pass each.
class LinearResampler {
public:
    LinearResampler(const std::vector<double>& from_nm, const std::vector<double>& at_nm);
    size_t size() const { return m_lo.size(); }
    // out[j] = value at at_nm[j]; `from` has from_nm.size() values.
    template <typename T, typename U>
    void apply(const T* from, U* out) const {
        for (size_t j = 0; j < m_lo.size(); ++j)
            out[j] = U((1.0 - m_t[j]) * from[m_lo[j]] + m_t[j] * from[m_lo[j] + 1]);
    }
    std::vector<double> apply(const std::vector<double>& from) const;

private:
    std::vector<size_t> m_lo;
    std::vector<double> m_t;
};

// Quantiles of a sample (linear interpolation between order statistics, as numpy's default);
// NaNs are skipped; an empty (or all-NaN) sample gives NaN.
double quantile(std::vector<double> values, double q);

}  // namespace skinspace
