#include "bake/simulate_tone.h"

#include <cmath>
#include <stdexcept>

#include "mc/analog.h"
#include "mc/white.h"

namespace skinspace {

Estimator parse_estimator(const std::string& n) {
    if (n == "white") return Estimator::White;
    if (n == "analog") return Estimator::Analog;
    throw std::invalid_argument("estimator '" + n + "' is not one of: white, analog");
}

ToneSimulation simulate_tone(const SkinOptics& optics, const SkinParams& p,
                             const std::vector<double>& wavelengths_nm, uint64_t walks,
                             Estimator estimator, ExitBoundary boundary, uint64_t seed) {
    optics.check_params(p);
    for (double l : wavelengths_nm) optics.check_wavelength(l);
    ToneSimulation out;
    out.wavelengths_nm = wavelengths_nm;
    double t_cm = p.thickness_um * 1e-4;
    for (double l : wavelengths_nm) {
        mc::Medium m;
        m.mu_s_per_cm = optics.mu_s_per_cm(l);
        m.g = optics.g(l);
        m.n_inside = optics.config().refractive_index;
        m.boundary = boundary == ExitBoundary::Fresnel ? mc::Boundary::Fresnel : mc::Boundary::IndexMatched;
        double ae = optics.mu_a_epidermis_per_cm(p, l), ad = optics.mu_a_dermis_per_cm(p, l);
        uint64_t stream = uint64_t(std::llround(l * 1000.0));
        if (estimator == Estimator::Analog) {
            out.estimates.push_back(mc::simulate_analog(m, t_cm, ae, ad, walks, seed, stream));
        } else {
            mc::WhiteWalks w = mc::trace_white(m, {t_cm}, std::min(ae, ad), walks, seed, stream);
            out.estimates.push_back(mc::reweight_white(w, 0, ae, ad));
        }
    }
    return out;
}

}  // namespace skinspace
