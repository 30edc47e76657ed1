// Reference values, fast version: 2e4 walks, within 4 standard errors plus the reference's
// accuracy: a 4-sigma excursion has two-sided probability 6e-5 per check, so these fixed-seed
// checks fail only on a real bias. The same cases at 1e6 walks: reference_slowtest.cpp.
#include "reference_cases.h"

namespace skinspace::mc::reference {
namespace {

constexpr double kSigma = 4.0;
constexpr uint64_t kWalks = 20'000;

TEST(ReferenceFast, Analog) { check_analog(kWalks, kSigma, 100); }
TEST(ReferenceFast, White) { check_white(kWalks, kSigma, 200); }

}  // namespace
}  // namespace skinspace::mc::reference
