// Rounding to integers without libm calls: the baseline x86-64 has no roundss/roundsd (SSE4.1),
// so std::floor / std::ceil / std::llround compile to calls or to long bit-twiddling sequences
// (llround was 1 % of a run). Each gives exactly the standard function's result over its stated
// range.
#pragma once

#include <cmath>
#include <cstdint>

namespace svg360 {

// std::llround (halves away from zero) for |x| < 2^52. x - trunc(x) is exact there.
inline int64_t RoundHalfAway(double x) {
  const int64_t t = int64_t(x);
  const double fraction = x - double(t);
  return t + (fraction >= 0.5) - (fraction <= -0.5);
}

// int(std::floor(x)) for |x| < 2^30.
inline int FloorIndex(double x) {
  const int i = int(x);  // truncates toward zero
  return i - (x < i);
}

// int(std::floor(x)) and int(std::ceil(x)) for |x| < 2^30; values beyond (a Gaussian of
// unbounded extent, NaN) saturate at +-2^30 instead of being undefined.
// (Comparisons, not std::fmin/fmax: those are libm calls at the baseline x86-64. NaN -> -2^30.)
inline float SaturateIndexRange(float x) {
  constexpr float kLimit = 1073741824.f;
  x = x > -kLimit ? x : -kLimit;
  return x < kLimit ? x : kLimit;
}
inline int FloorIndex(float x) {
  x = SaturateIndexRange(x);
  const int i = int(x);
  return i - (x < float(i));
}
inline int CeilIndex(float x) {
  x = SaturateIndexRange(x);
  const int i = int(x);
  return i + (x > float(i));
}

}  // namespace svg360
