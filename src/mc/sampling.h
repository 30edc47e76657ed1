#pragma once
// Sampling primitives of the random walk. Randomness is passed in (uniforms u in [0, 1)) so
// each law can be tested deterministically. All functions are pure: thread-safe, no throws
// (arguments are validated once per run by validate(Medium), not here in the hot loop).
//
// Coordinates: z is depth into the tissue (z = 0 the surface, +z points inward); directions
// are unit vectors, uz their z component (uz > 0: heading deeper).
#include <algorithm>
#include <cmath>

namespace skinspace::mc {

inline constexpr double kPi = 3.14159265358979323846;

struct Direction {
    double x, y, z;
};

// Henyey-Greenstein phase function value p(cos_theta) for anisotropy g in (-1, 1), per
// steradian: integrates to 1 over the sphere (so p = 1/(4 pi) at g = 0).
inline double hg_phase(double g, double cos_theta) {
    const double denom = 1.0 + g * g - 2.0 * g * cos_theta;
    return (1.0 - g * g) / (4.0 * kPi * denom * std::sqrt(denom));
}

// Samples cos(theta) of the HG phase function by inverting its CDF (Henyey & Greenstein 1941;
// same form as MCML, Wang et al. 1995). g in (-1, 1), u in [0, 1); result in [-1, 1], mean g.
// Below |g| = 1e-6 the closed form loses accuracy to cancellation (error ~ 1e-16/g), so the
// isotropic law is used; the mean-cosine error that introduces is < 1e-6.
inline double sample_hg_cos_theta(double g, double u) {
    if (std::abs(g) < 1e-6) return 1.0 - 2.0 * u;
    const double s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
    const double c = (1.0 + g * g - s * s) / (2.0 * g);
    return std::clamp(c, -1.0, 1.0);  // rounding can push |c| a few ulp past 1
}

// The same law with the per-g constants precomputed, for the walk loops (one division and one
// multiply per sample instead of two divisions). Bitwise equal to sample_hg_cos_theta is not
// promised (the rounding differs); the law is the same.
class HgSampler {
public:
    explicit HgSampler(double g)
        : m_isotropic(std::abs(g) < 1e-6), m_one_plus_g2(1.0 + g * g), m_one_minus_g2(1.0 - g * g),
          m_one_minus_g(1.0 - g), m_two_g(2.0 * g), m_inv_two_g(m_isotropic ? 0.0 : 0.5 / g) {}

    double operator()(double u) const {
        if (m_isotropic) return 1.0 - 2.0 * u;
        const double s = m_one_minus_g2 / (m_one_minus_g + m_two_g * u);
        return std::clamp((m_one_plus_g2 - s * s) * m_inv_two_g, -1.0, 1.0);
    }

private:
    bool m_isotropic;
    double m_one_plus_g2, m_one_minus_g2, m_one_minus_g, m_two_g, m_inv_two_g;
};

// cos(pi u) for u in [0, 1], absolute error < 1e-15: cos(pi u) = -sin(pi (u - 1/2)) and the
// sine's Taylor series through x^19 on |x| <= pi/2 (truncation error < 3e-16). Used for the
// scattering azimuth, where it is several times cheaper than std::cos (no range reduction).
inline double cos_pi(double u) {
    const double x = kPi * (u - 0.5);
    const double x2 = x * x;
    // Horner in x^2 over the coefficients (-1)^k / (2k+1)!, k = 0..9.
    double p = -1.0 / 121645100408832000.0;          // -1/19!
    p = p * x2 + 1.0 / 355687428096000.0;            //  1/17!
    p = p * x2 - 1.0 / 1307674368000.0;              // -1/15!
    p = p * x2 + 1.0 / 6227020800.0;                 //  1/13!
    p = p * x2 - 1.0 / 39916800.0;                   // -1/11!
    p = p * x2 + 1.0 / 362880.0;                     //  1/9!
    p = p * x2 - 1.0 / 5040.0;                       // -1/7!
    p = p * x2 + 1.0 / 120.0;                        //  1/5!
    p = p * x2 - 1.0 / 6.0;                          // -1/3!
    p = p * x2 + 1.0;
    return -x * p;
}

// New direction after scattering by polar angle theta (cos_theta) and azimuth phi about the
// old direction `d` (unit vector). Standard MCML rotation; near |d.z| = 1 the general formula
// divides by sqrt(1 - d.z^2), so the axis-aligned form is used instead.
inline Direction rotate_direction(const Direction& d, double cos_theta, double phi) {
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    const double cos_phi = std::cos(phi), sin_phi = std::sin(phi);
    const double tmp = 1.0 - d.z * d.z;
    if (tmp < 1e-12) {
        const double sign = d.z >= 0.0 ? 1.0 : -1.0;
        return {sin_theta * cos_phi, sin_theta * sin_phi, sign * cos_theta};
    }
    const double r = std::sqrt(tmp);
    return {sin_theta * (d.x * d.z * cos_phi - d.y * sin_phi) / r + d.x * cos_theta,
            sin_theta * (d.y * d.z * cos_phi + d.x * sin_phi) / r + d.y * cos_theta,
            -sin_theta * cos_phi * r + d.z * cos_theta};
}

// z component of rotate_direction(d, cos_theta, phi) given only d.z and cos(phi): the new
// depth cosine does not depend on d.x, d.y. The walks of this stage tally only quantities
// integrated over the lateral plane of a laterally infinite medium, so they track (z, uz)
// alone and use this (no sin, no lateral coordinates).
inline double scatter_uz(double uz, double cos_theta, double cos_phi) {
    const double sin_theta = std::sqrt(std::max(0.0, 1.0 - cos_theta * cos_theta));
    const double r = std::sqrt(std::max(0.0, 1.0 - uz * uz));
    return std::clamp(uz * cos_theta - sin_theta * cos_phi * r, -1.0, 1.0);
}

// Cosine-weighted (Lambertian) direction into the medium: pdf cos(theta)/pi on the inward
// hemisphere. u1, u2 in [0, 1). Result has z = sqrt(u1) in [0, 1).
inline Direction sample_cosine_inward(double u1, double u2) {
    const double cos_theta = std::sqrt(u1);
    const double sin_theta = std::sqrt(1.0 - u1);
    const double phi = 2.0 * kPi * u2;
    return {sin_theta * std::cos(phi), sin_theta * std::sin(phi), cos_theta};
}

// Unpolarised Fresnel reflectance for light inside a medium of index n_inside hitting a flat
// boundary with index n_outside, at incidence cosine cos_i in [0, 1] (Born & Wolf; mean of the
// s and p reflectances). Returns 1 beyond the critical angle (total internal reflection), 0 for
// n_inside == n_outside, ((n1 - n2)/(n1 + n2))^2 at cos_i = 1.
inline double fresnel_reflectance(double n_inside, double n_outside, double cos_i) {
    cos_i = std::clamp(cos_i, 0.0, 1.0);
    if (n_inside == n_outside) return 0.0;
    const double eta = n_inside / n_outside;
    const double sin_t_sqr = eta * eta * (1.0 - cos_i * cos_i);
    if (sin_t_sqr >= 1.0) return 1.0;
    const double cos_t = std::sqrt(1.0 - sin_t_sqr);
    const double rs = (n_inside * cos_i - n_outside * cos_t) / (n_inside * cos_i + n_outside * cos_t);
    const double rp = (n_inside * cos_t - n_outside * cos_i) / (n_inside * cos_t + n_outside * cos_i);
    return 0.5 * (rs * rs + rp * rp);
}

}  // namespace skinspace::mc
