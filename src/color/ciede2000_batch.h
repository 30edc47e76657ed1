#pragma once
// CIEDE2000 colour differences of many colour pairs at once, in float, in loops that vectorise
// (8 pairs a vector on AVX2, 4 on SSE2). The same formula, branches and conventions as the
// double ciede2000() (ciede2000.h: Sharma, Wu & Dalal 2005) with kL = kC = kH = 1, and the same
// CIELAB as xyz_to_lab() (cielab.h: the linear segment of f below (6/29)^3 is kept, negative
// X, Y, Z take it too). For the texture inversion's per-pixel fit residual.
//
// Accuracy against ciede2000(xyz_to_lab(...)) in double on the same float inputs, over 100k
// random pairs (tests/color/ciede2000_batch_test.cpp, which derives and asserts 8e-4 and 1e-4):
// max |error| 9e-5 for dE00 <= 10, max relative error 7e-6 above, RMS 1e-5. It is dominated
// by the float rounding of f(t) ~ 1, which a* = 500 (fx - fy) amplifies. Identical colours give
// exactly 0 (both colours go through the same operations). One thread runs ~17x as many pairs
// a second as the scalar double path (tools/bench/color_bench, AVX2 clone).
//
// One exception to "the same branches": CIEDE2000 is discontinuous where the two hues are 180
// degrees apart (the mean hue jumps by 180 degrees). The double code puts |dh'| <= 180 + 1e-9
// on the no-wrap side; here the margin is 5e-4 degrees (above the float rounding of the hue
// angles, ~1e-4 degrees), so pairs whose hue difference lies within a few float roundings of
// 180 degrees may fall on the other side than in double. Exact antipodes (Sharma's pairs 10
// and 14) fall on the same side.
//
// Inputs are structure-of-arrays; out[i] is the difference of pair i. out may be the same array
// as one of the inputs (in place) but must not partially overlap one. Non-finite input (NaN,
// +-Inf, or an X / Xn that overflows float) gives out[i] = NaN for that pair only; every finite
// input gives a finite, non-negative result (for the Lab variant: finite while |L*|, |a*|, |b*|
// <= 1e18). Single-threaded, reentrant, does not allocate; callers that want threads split the
// range. Throws std::invalid_argument (ciede2000_xyz_batch) when a white component is not
// positive and finite, before touching out.
#include <cstddef>

namespace skinspace {

// Pair i: (x1[i], y1[i], z1[i]) and (x2[i], y2[i], z2[i]), CIE XYZ on the scale of white_xyz
// (use ColorMatcher::white_xyz(), Y = 1 for the white), converted to CIELAB relative to
// white_xyz = {Xn, Yn, Zn}.
void ciede2000_xyz_batch(const float* x1, const float* y1, const float* z1, const float* x2,
                         const float* y2, const float* z2, std::size_t n,
                         const float white_xyz[3], float* out);

// Pair i: (l1[i], a1[i], b1[i]) and (l2[i], a2[i], b2[i]), CIELAB.
void ciede2000_lab_batch(const float* l1, const float* a1, const float* b1, const float* l2,
                         const float* a2, const float* b2, std::size_t n, float* out);

}  // namespace skinspace
