// The library's only hand-written elementary functions (docs/performance.md, "Hand-written
// numerics", measured there at 10,000 UAVs): the sine, cosine and arctangent of the small
// angles the plant step and the moving air take every step — a flight-path angle, a course's
// change over a step, a crab angle — by their Taylor series, libm's beyond. Private to the
// library.
#pragma once

#include <cmath>

namespace uavform::small_angle {

// a0 + a1 z + … + a7 z⁷ by Estrin's scheme (powers of z in parallel: a short dependency chain).
[[gnu::always_inline]] inline double estrin8(double z, const double (&a)[8]) {
  const double z2 = z * z, z4 = z2 * z2;
  return ((a[0] + a[1] * z) + z2 * (a[2] + a[3] * z)) +
         z4 * ((a[4] + a[5] * z) + z2 * (a[6] + a[7] * z));
}

// sin and cos through x^15 / x^14 for |x| <= 1/2 (first omitted terms below 1e-18: within
// rounding of libm's values); libm beyond.
[[gnu::always_inline]] inline void sincos(double x, double& s, double& c) {
  if (!(std::abs(x) <= 0.5)) {
    s = std::sin(x);
    c = std::cos(x);
    return;
  }
  static constexpr double ks[8] = {
      1.0,          -1.0 / 6,        1.0 / 120,        -1.0 / 5040,
      1.0 / 362880, -1.0 / 39916800, 1.0 / 6227020800, -1.0 / 1307674368000};
  static constexpr double kc[8] = {
      1.0,         -0.5,           1.0 / 24,        -1.0 / 720,
      1.0 / 40320, -1.0 / 3628800, 1.0 / 479001600, -1.0 / 87178291200};
  const double z = x * x;
  s = x * estrin8(z, ks);
  c = estrin8(z, kc);
}

// atan(y / x) for x > 0 and |y / x| <= 1/8 by its series through the 15th power (the first
// omitted term x^17/17 is below 2.1e-16 of the value: about one ulp); atan2 beyond.
[[gnu::always_inline]] inline double atan2(double y, double x) {
  const double t = y / x;
  if (!(x > 0.0) || !(std::abs(t) <= 0.125)) return std::atan2(y, x);
  static constexpr double a[8] = {1.0,     -1.0 / 3,  1.0 / 5,  -1.0 / 7,
                                  1.0 / 9, -1.0 / 11, 1.0 / 13, -1.0 / 15};
  return t * estrin8(t * t, a);
}

}  // namespace uavform::small_angle
