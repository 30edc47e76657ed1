#pragma once
// ForwardMap: skin parameters -> colour (CIE XYZ, linear sRGB, CIELAB under D65 / CIE 1931
// 2-degree) and -> reflectance spectrum, by 5-D multilinear interpolation of a baked table in
// its warped axes u = warp(value) (grid.h; MODEL.md "table axis (warp)").
//
// What is interpolated, and why:
//   * colour: ln X, ln Y, ln Z of the node colours (ColorInterpolation::log_xyz, default), then
//     exp. Reflectance falls roughly exponentially with the absorbers, so ln XYZ is closer to
//     linear in u than XYZ is. forward_accuracy_tool on a 12/4/8/4/8-node, 20k-walk table
//     (600 typical tones): median dE00 0.26 (ln XYZ) vs 0.45 (XYZ), p99 0.82 vs 1.14.
//     ColorInterpolation::xyz is kept for the comparison. Linear sRGB = the D65 matrix of
//     srgb.h times XYZ; CIELAB from XYZ with the D65 white. (Both are computed from the
//     interpolated XYZ, so the three outputs are always consistent with each other.)
//   * spectrum: the PCA coefficients of ln R (a linear map of ln R, so this is the same as
//     interpolating ln R), then exp; for tables stored in full, ln R of the 32 corners.
//
// Outside the ranges: each parameter is clamped to its axis range [min, max] (non-finite
// values go to the axis minimum) and `clamped` is set in the result; the colour is then the
// colour of the clamped tone. Nothing throws for bad parameters.
//
// Jacobian: xyz_warped() returns d XYZ / d u (3 x 5), exact for the multilinear map inside a
// cell (one-sided at cell faces: the cell containing u from above is used, except at u_max).
//
// Other illuminants / observers: compute the spectrum and pass it to a ColorMatcher built on
// table().wavelengths_nm (xyz_with()).
//
// Batches: colors() and spectra() are the fast path (forward_batch.cpp): float interpolation,
// vectorised exp / cbrt, AVX2 kernels where the CPU has it. They agree with color() /
// spectrum(), the double reference path, to within 1e-5 relative (tests/forward/
// forward_batch_test.cpp; on lut/default.h5, forward_batch_slowtest.cpp measures 8e-7 for XYZ
// and 3e-6 for R). Results may differ in the last bits between CPUs with and without AVX2.
// They clamp and flag the same way, except that clamping is decided on the parameter value rather than on u (the two differ
// only when a value beyond a bound warps to the bound's u by rounding).
//
// A table read without its spectra (SkinTable::spectra_loaded false, load_colour_table): the
// colour paths work as on a full table; spectrum(), spectra() and xyz_with() throw
// std::logic_error (SkinTable::require_spectra), before any OpenMP loop.
//
// Thread-safety: immutable after construction; every const method may be called concurrently.
// The batch methods run an OpenMP loop (static schedule) over their items.
// Throws (constructor): std::invalid_argument when the table has no nodes, an axis with fewer
// than 2 nodes, or colour / spectrum arrays of the wrong size.
#include <array>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "color/color_matcher.h"
#include "physics/skin_params.h"
#include "table/skin_table.h"

namespace skinspace {

enum class ColorInterpolation { log_xyz, xyz };

using WarpedParams = std::array<double, kParamCount>;  // u per axis, axis order of grid.h

struct ForwardColor {
    Eigen::Vector3d xyz = Eigen::Vector3d::Zero();
    Eigen::Vector3d rgb_linear = Eigen::Vector3d::Zero();
    Eigen::Vector3d lab = Eigen::Vector3d::Zero();
    bool clamped = false;  // some parameter was outside its range (or not finite) and clamped
};

class ForwardMap {
public:
    explicit ForwardMap(std::shared_ptr<const SkinTable> table,
                        ColorInterpolation interpolation = ColorInterpolation::log_xyz);

    const SkinTable& table() const { return *m_table; }
    const std::shared_ptr<const SkinTable>& table_ptr() const { return m_table; }
    ColorInterpolation interpolation() const { return m_interpolation; }
    const Eigen::Vector3d& white_xyz() const { return m_white; }

    // Parameters <-> warped coordinates (no clamping).
    WarpedParams to_warped(const SkinParams& p) const;
    SkinParams from_warped(const WarpedParams& u) const;
    // Clamps u into the table's box; true when anything changed (NaN -> u_min).
    bool clamp_warped(WarpedParams& u) const;
    double u_min(int axis) const { return m_u_min[axis]; }
    double u_max(int axis) const { return m_u_max[axis]; }

    ForwardColor color(const SkinParams& p) const;
    // XYZ at warped coordinates (clamped first); with `jacobian`, also d XYZ / d u.
    Eigen::Vector3d xyz_warped(const WarpedParams& u,
                               Eigen::Matrix<double, 3, kParamCount>* jacobian = nullptr) const;

    // Whether the spectrum paths below work (the table was read with its spectra).
    bool has_spectra() const { return m_table->spectra_loaded; }
    // Reflectance on table().wavelengths_nm (writes wavelengths() values); returns `clamped`.
    bool spectrum(const SkinParams& p, double* out) const;
    std::vector<double> spectrum(const SkinParams& p) const;
    // XYZ under another illuminant / observer (matcher on table().wavelengths_nm).
    Eigen::Vector3d xyz_with(const SkinParams& p, const ColorMatcher& matcher) const;

    // Batches (fast path, see above; OpenMP over items). spectra: n x wavelengths() floats,
    // row-major; `clamped`, when given, receives n flags.
    void colors(const SkinParams* p, size_t n, ForwardColor* out) const;
    void spectra(const SkinParams* p, size_t n, float* out, bool* clamped = nullptr) const;

    static constexpr int kColorBlock = 16;  // items per vectorised step of colors()

private:
    struct Cell {
        size_t base = 0;                      // node index of the lower corner
        std::array<double, kParamCount> f{};  // fraction within the cell, 0..1
    };
    struct FastCell {
        size_t base = 0;
        float f[kParamCount] = {};
        bool clamped = false;
    };
    Cell locate(const WarpedParams& u) const;
    void spectrum_coefficients(const Cell& c, double* coef) const;
    // Fast path (forward_batch.cpp).
    FastCell locate_fast(const SkinParams& p) const;
    void colors_block(const SkinParams* p, int n, ForwardColor* out) const;  // n <= kColorBlock
    bool spectrum_fast(const SkinParams& p, float* out) const;

    std::shared_ptr<const SkinTable> m_table;
    ColorInterpolation m_interpolation;
    std::array<double, kParamCount> m_u_min{}, m_u_max{}, m_step{};
    std::array<int, kParamCount> m_nodes{};
    std::array<size_t, kParamCount> m_stride{};
    std::array<size_t, 32> m_corner_offset{};  // node offset of corner c (bit d = axis d upper)
    std::array<double, kParamCount> m_min{}, m_max{}, m_inv_step{};  // value range; 1 / m_step
    std::array<Warp, kParamCount> m_warp{};
    // N x 4: ln X, ln Y, ln Z (or X, Y, Z), 0 per node, so that a node and its upper
    // thickness neighbour are 8 contiguous floats (one AVX load in colors()).
    std::vector<float> m_color;
    std::array<size_t, 16> m_corner4{};  // 4 x m_corner_offset[c], c < 16 (axis 4 lower), floats
    Eigen::Matrix3d m_xyz_to_rgb;
    std::vector<float> m_basis_t;  // W x C (transposed PCA basis, contiguous per wavelength)
    Eigen::Vector3d m_white;
};

}  // namespace skinspace
