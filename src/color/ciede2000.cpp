#include "color/ciede2000.h"

#include <cmath>

namespace skinspace {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kPow257 = 6103515625.0;  // 25^7, the chroma constant of the G and R_C terms
// Hue differences within this many degrees of 180 count as 180 (see header): far below any
// meaningful hue difference, far above the rounding error of atan2 on Lab values.
constexpr double kHueTieDeg = 1e-9;

double deg(double rad) { return rad * 180.0 / kPi; }
double rad(double deg) { return deg * kPi / 180.0; }

double hue_deg(double b, double a_prime) {
    if (b == 0.0 && a_prime == 0.0) return 0.0;
    double h = deg(std::atan2(b, a_prime));
    return h < 0.0 ? h + 360.0 : h;
}

}  // namespace

double ciede2000(const Eigen::Vector3d& lab1, const Eigen::Vector3d& lab2,
                 const Ciede2000Weights& weights) {
    const double l1 = lab1.x(), a1 = lab1.y(), b1 = lab1.z();
    const double l2 = lab2.x(), a2 = lab2.y(), b2 = lab2.z();

    const double c_bar = 0.5 * (std::hypot(a1, b1) + std::hypot(a2, b2));
    const double c_bar7 = std::pow(c_bar, 7.0);
    const double g = 0.5 * (1.0 - std::sqrt(c_bar7 / (c_bar7 + kPow257)));
    const double a1p = (1.0 + g) * a1, a2p = (1.0 + g) * a2;
    const double c1p = std::hypot(a1p, b1), c2p = std::hypot(a2p, b2);
    const double h1p = hue_deg(b1, a1p), h2p = hue_deg(b2, a2p);

    const double dl = l2 - l1;
    const double dc = c2p - c1p;
    const bool achromatic = c1p * c2p == 0.0;
    const double dh_raw = h2p - h1p;
    double dh = 0.0;
    if (!achromatic) {
        if (std::abs(dh_raw) <= 180.0 + kHueTieDeg) dh = dh_raw;
        else if (dh_raw > 180.0) dh = dh_raw - 360.0;
        else dh = dh_raw + 360.0;
    }
    const double d_big_h = 2.0 * std::sqrt(c1p * c2p) * std::sin(rad(dh) / 2.0);

    const double l_bar = 0.5 * (l1 + l2);
    const double cp_bar = 0.5 * (c1p + c2p);
    double h_bar = h1p + h2p;
    if (!achromatic) {
        if (std::abs(dh_raw) <= 180.0 + kHueTieDeg) h_bar = 0.5 * (h1p + h2p);
        else if (h1p + h2p < 360.0) h_bar = 0.5 * (h1p + h2p + 360.0);
        else h_bar = 0.5 * (h1p + h2p - 360.0);
    }

    const double t = 1.0 - 0.17 * std::cos(rad(h_bar - 30.0)) + 0.24 * std::cos(rad(2.0 * h_bar)) +
                     0.32 * std::cos(rad(3.0 * h_bar + 6.0)) - 0.20 * std::cos(rad(4.0 * h_bar - 63.0));
    const double d_theta = 30.0 * std::exp(-std::pow((h_bar - 275.0) / 25.0, 2.0));
    const double cp_bar7 = std::pow(cp_bar, 7.0);
    const double r_c = 2.0 * std::sqrt(cp_bar7 / (cp_bar7 + kPow257));
    const double l50 = (l_bar - 50.0) * (l_bar - 50.0);
    const double s_l = 1.0 + 0.015 * l50 / std::sqrt(20.0 + l50);
    const double s_c = 1.0 + 0.045 * cp_bar;
    const double s_h = 1.0 + 0.015 * cp_bar * t;
    const double r_t = -std::sin(rad(2.0 * d_theta)) * r_c;

    const double tl = dl / (weights.k_l * s_l);
    const double tc = dc / (weights.k_c * s_c);
    const double th = d_big_h / (weights.k_h * s_h);
    return std::sqrt(tl * tl + tc * tc + th * th + r_t * tc * th);
}

}  // namespace skinspace
