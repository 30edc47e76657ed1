#pragma once
// The small test table's inverse and a coarse RGB cache of it, built once per test executable
// (inline statics) and shared by the cache and exposure tests.
#include <memory>

#include "forward/maps_fixture.h"
#include "inverse/rgb_cache.h"

namespace skinspace::testing {

constexpr int kTestCacheResolution = 24;

inline const InverseMap& test_inverse() {
    static InverseMap inv(std::make_shared<const ForwardMap>(maps_table()));
    return inv;
}

inline const RgbCache& test_cache() {
    static RgbCache c = [] {
        RgbCacheOptions o;
        o.resolution = kTestCacheResolution;
        o.continuation_passes = 1;  // keeps the default suite fast; the refined path needs none
        // The consistency passes as shipped (default), so that the cache tests read the
        // lattice the CLI builds (~half the build's time at 24^3).
        o.consistency_passes = RgbCacheOptions{}.consistency_passes;
        return RgbCache::build(test_inverse(), o);
    }();
    return c;
}

}  // namespace skinspace::testing
