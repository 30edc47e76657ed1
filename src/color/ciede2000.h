#pragma once
// CIEDE2000 colour difference (CIE 142-2001; implementation as in G. Sharma, W. Wu, E. N. Dalal,
// "The CIEDE2000 color-difference formula: implementation notes, supplementary test data, and
// mathematical observations", Color Res. Appl. 30:21-30 (2005), doi:10.1002/col.20070).
//
// Inputs are CIELAB (L* 0..100 typical; any finite values accepted). Parametric factors
// kL = kC = kH = 1 by default (reference conditions). Symmetric in its arguments; 0 for
// identical colours. Hue differences of exactly 180 degrees are a discontinuity of the formula
// (Sharma et al. section "mathematical observations"); such pairs follow the |dh| <= 180
// branch, as Sharma's test data do, also when rounding puts them 1e-12 degrees beyond.
// Pure function, thread-safe, does not throw.
#include <Eigen/Core>

namespace skinspace {

struct Ciede2000Weights {
    double k_l = 1.0;  // lightness
    double k_c = 1.0;  // chroma
    double k_h = 1.0;  // hue
};

double ciede2000(const Eigen::Vector3d& lab1, const Eigen::Vector3d& lab2,
                 const Ciede2000Weights& weights = {});

}  // namespace skinspace
