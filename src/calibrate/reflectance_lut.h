#pragma once
// Per-wavelength reflectance lookup for calibration: R(mu_a,epi, mu_a,derm, t) of the two-layer
// model at one wavelength, from one set of white walks (mc/white.h) reweighted to a lattice of
// absorptions (bake/path_reweight.h) at a lattice of epidermis thicknesses.
//
// Why a lattice: calibration evaluates the model for every spectrum, every fit iteration and
// every global constant; a per-walk sum (N walks) per evaluation would cost ~1e4 times more.
// Absorption-only changes of the model (baseline, water, chromophore concentrations) only move
// the point (a, b) at which the lattice is read, so they cost nothing extra.
// Scattering: since both layers share mu_s and g, scaling mu_s by k at fixed g is a change of
// length unit: R(k mu_s, a, b, t) = R(mu_s, a / k, b / k, k t) exactly (index-matched or Fresnel
// top, semi-infinite dermis). So a new scattering magnitude k(lambda) = mu_s'_new / mu_s'_walks
// (g unchanged) is read off the same lattice; read() takes k.
//
// Lattice: ln a and ln b on kAbsorptionNodes points from kAbsorptionMinPerCm to
// kAbsorptionMaxPerCm, t from 0 to max_thickness_um uniform in sqrt(t) (R changes fastest with
// t where the epidermis is thin, as in the table's own warp); trilinear interpolation of ln R
// in (ln a, ln b, sqrt t). Points outside are clamped to the lattice (the caller's bounds keep
// them inside: lowest absorption of any bound model >= kAbsorptionMinPerCm, k t <= max).
// Interpolation error: ln R is smooth in ln mu_a; at 1.23 x per node the error of linear
// interpolation is below 1e-3 relative for skin tones (checked against the exact reweighting in
// tests/calibrate); the Monte Carlo noise at the default 6000 walks is ~1 % (common to every
// spectrum at that wavelength).
// Deterministic: fixed seed per wavelength index; results independent of the thread count
// (trace_white's contract; the reweighting is single-threaded).
// Thread-safety: immutable after build; read() is const.
#include <cstdint>
#include <vector>

#include "physics/skin_optics.h"

namespace skinspace {

constexpr double kAbsorptionMinPerCm = 0.01;
constexpr double kAbsorptionMaxPerCm = 6000.0;
constexpr int kAbsorptionNodes = 64;

struct LutOptions {
    uint64_t walks = 6000;            // per wavelength
    uint64_t seed = 14;
    double max_thickness_um = 720;    // covers t = 350 um scaled by k <= 2
    int thickness_nodes = 41;         // uniform in sqrt(t): 7 um apart at 27 um, 25 um at 350 um
    // Roulette bound of the walks: this share of the smallest absorption the fitted models can
    // have (the caller passes that smallest absorption per wavelength).
    double roulette_share = 1.0;
};

class ReflectanceLut {
public:
    // mu_a_floor_per_cm: the least absorption (either layer) any evaluated model will have at
    // this wavelength (the walks' roulette bound, mc/white.h). Throws what trace_white throws.
    ReflectanceLut(const SkinOptics& optics, double wavelength_nm, double mu_a_floor_per_cm, size_t index,
                   const LutOptions& options = {});

    // R at absorptions a (epidermis), b (dermis) [cm^-1], thickness t [um], scattering scale k.
    double read(double a_per_cm, double b_per_cm, double thickness_um, double k = 1.0) const;
    double wavelength_nm() const { return m_wavelength_nm; }
    uint64_t scatter_events() const { return m_events; }

private:
    double m_wavelength_nm = 0;
    double m_sqrt_t_step = 0;  // sqrt(um)
    int m_t_nodes = 0;
    uint64_t m_events = 0;
    std::vector<float> m_ln_r;  // [t][a][b]
};

}  // namespace skinspace
