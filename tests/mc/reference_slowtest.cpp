// Reference values, slow version: 1e6 walks per case and estimator, within 3 standard errors
// plus the reference's accuracy (added linearly); at 1e6 walks sigma ~ 3e-4, so this resolves
// a bias of ~1e-3.
#include "reference_cases.h"

namespace skinspace::mc::reference {
namespace {

constexpr double kSigma = 3.0;
constexpr uint64_t kWalks = 1'000'000;

TEST(ReferenceSlow, Analog) { check_analog(kWalks, kSigma, 300); }
TEST(ReferenceSlow, White) { check_white(kWalks, kSigma, 400); }

}  // namespace
}  // namespace skinspace::mc::reference
