#pragma once
// The batch path of the RGB-cube cache (method cache, inverter.h): many colours at once, with
// the same outputs as RgbCache::invert (parameters, occlusion, true residual, in-gamut flag, uncertainties).
//
// Every hit's interpolated solution gets its true residual first, in one float batch through
// the forward map (ForwardMap::colors) and CIEDE2000. With refine = untrusted, a hit is taken
// as is when its cell is trusted (the build's centre check passed, 8 solved corners) or when
// that residual is already <= refine_above_de00: the fit could only move it within the same
// basin, by less than that. The others (and every colour with refine = always, and misses) go
// through RgbCache::invert with FLANN fallback, each distinct colour (exact float bits) once.
// refine = never takes every hit as is. `outcome` (optional, n entries) receives per colour
// kCacheOutcome*: what the stats count, so that a caller that inverts each distinct colour once
// (color_memo.h) can count per pixel. So the residual of a taken colour is bounded by
// refine_above_de00 or by the cell check, and the rest is the per-colour path's result
// (tests/image/texture_pipeline_test.cpp compares both).
// Thread-safety: const inputs; OpenMP inside.
#include "inverse/inverter.h"

namespace skinspace {

constexpr uint8_t kCacheOutcomeTaken = 0;    // the interpolated lookup as is
constexpr uint8_t kCacheOutcomeRefined = 1;  // a hit that went to the fit
constexpr uint8_t kCacheOutcomeMissed = 2;   // a miss (then fitted through the fallback)

void invert_with_cache(const InverseMap& inverse, const RgbCache& cache, CacheRefine refine, const float* rgb,
                       size_t n, InverseResult* out, double refine_above_de00 = kRefineAboveDe00,
                       InverterStats* stats = nullptr, uint8_t* outcome = nullptr);

}  // namespace skinspace
