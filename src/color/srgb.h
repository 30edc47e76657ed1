#pragma once
// CIE XYZ <-> linear sRGB (Rec.709 / sRGB primaries, D65; IEC 61966-2-1) and the sRGB transfer
// curve.
//
// Which matrix: derived from the Rec.709 primaries R(0.64,0.33) G(0.30,0.60) B(0.15,0.06) and
// the *realised* spectral white srgb_white_xyz() = ColorMatcher(any grid, D65, 2-degree)
// .white_xyz() = (0.9504296694, 1, 1.0888005470), not from the rounded IEC matrix nor from the
// chromaticity-defined white (0.3127, 0.3290) -> (0.950456, 1, 1.089058). Why: the inversion
// maps albedo RGB to spectra, and a perfect (or any spectrally flat) reflector must come out
// exactly neutral, (1,1,1) * R, under D65/2-degree. With the published 4-decimal IEC matrix it
// comes out (0.99989, 1.00011, 0.99980); with the chromaticity white, blue is 2.7e-4 off. The
// entries differ from the IEC 61966-2-1 matrix by < 4e-4 (tested; the published -0.9689 is
// itself 3.4e-4 from the value its own primaries and white give).
// OCIO's "CIE XYZ-D65" space (config/ocio/config.ocio) uses the chromaticity-defined white, as
// colour-management software does; the difference is the same few 1e-4.
//
// Other illuminants: XYZ computed under illuminant A etc. is converted with this same D65
// matrix (no chromatic adaptation), so the white of A shows as orange: linear sRGB here is
// "what a D65-adapted sRGB display shows", the convention of spectral rendering.
//
// All functions are pure (thread-safe); none throws. Inputs are not clamped: out-of-gamut XYZ
// gives negative or > 1 components.
#include <Eigen/Core>

namespace skinspace {

// The working colour space of the maps, the inverse and the forward map's RGB: linear Rec.709
// primaries, D65 white, by its name in the shipped OCIO config (config/ocio/config.ocio). The
// one owner of the name.
inline constexpr const char* kWorkingColorSpace = "Linear Rec.709 (sRGB)";

// Realised D65 / CIE 1931 2-degree white of ColorMatcher (5 nm CIE summation over 380-780 nm),
// (0.9504296694, 1, 1.0888005470). A test recomputes it from config/data and checks it to 1e-12.
const Eigen::Vector3d& srgb_white_xyz();

// RGB -> XYZ matrix of an RGB space given by chromaticities (x, y) of its primaries and the XYZ
// of its white: columns are the primaries' XYZ scaled so that RGB (1,1,1) -> white_xyz.
Eigen::Matrix3d rgb_to_xyz_matrix(const Eigen::Vector2d& red_xy, const Eigen::Vector2d& green_xy,
                                  const Eigen::Vector2d& blue_xy, const Eigen::Vector3d& white_xyz);

const Eigen::Matrix3d& linear_srgb_to_xyz_matrix();
const Eigen::Matrix3d& xyz_to_linear_srgb_matrix();

inline Eigen::Vector3d xyz_to_linear_srgb(const Eigen::Vector3d& xyz) {
    return xyz_to_linear_srgb_matrix() * xyz;
}
inline Eigen::Vector3d linear_srgb_to_xyz(const Eigen::Vector3d& rgb) {
    return linear_srgb_to_xyz_matrix() * rgb;
}
// Batch: one colour per row.
Eigen::MatrixX3d xyz_to_linear_srgb_rows(const Eigen::Ref<const Eigen::MatrixX3d>& xyz_rows);
Eigen::MatrixX3d linear_srgb_to_xyz_rows(const Eigen::Ref<const Eigen::MatrixX3d>& rgb_rows);

// IEC 61966-2-1 transfer curve (per channel): encode = linear -> sRGB-encoded, decode inverse.
// Negative inputs are mirrored (sign * f(|v|)) so the functions stay monotonic and invertible.
double srgb_encode(double linear);
double srgb_decode(double encoded);

}  // namespace skinspace
