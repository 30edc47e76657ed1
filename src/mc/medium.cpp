#include "mc/medium.h"

#include <sstream>
#include <stdexcept>

namespace skinspace::mc {

namespace {

[[noreturn]] void fail(const char* what, double value, const char* range) {
    std::ostringstream msg;
    msg.precision(17);
    msg << "mc: " << what << " = " << value << " is invalid; valid range: " << range;
    throw std::invalid_argument(msg.str());
}

}  // namespace

void validate(const Medium& m) {
    if (!(m.mu_s_per_cm > 0) || !std::isfinite(m.mu_s_per_cm))
        fail("mu_s_per_cm", m.mu_s_per_cm, "(0, inf) cm^-1");
    if (!(m.g > -1.0 && m.g < 1.0)) fail("g", m.g, "(-1, 1)");
    if (!(m.n_inside > 0) || !std::isfinite(m.n_inside)) fail("n_inside", m.n_inside, "(0, inf)");
    if (!(m.n_outside > 0) || !std::isfinite(m.n_outside))
        fail("n_outside", m.n_outside, "(0, inf)");
    if (!(m.slab_thickness_cm > 0)) fail("slab_thickness_cm", m.slab_thickness_cm, "(0, inf] cm");
}

void require_non_negative_finite(double value, const char* what) {
    if (!(value >= 0) || !std::isfinite(value)) fail(what, value, "[0, inf)");
}

void require_walks(uint64_t walks) {
    if (walks == 0) fail("walks", 0.0, "[1, 2^64)");
}

}  // namespace skinspace::mc
