#pragma once
// log(1 + y) without branches or library calls, so that a loop of it vectorises (the means of
// exp(i m vartheta) over side-to-side stretches take one per stretch; libm's was a tenth of a
// sample). Finite y > -1; within 1 ulp of std::log1p (test_log1p).
//
// fdlibm's log1p as musl writes it: 1 + y = 2^k (1 + f) with sqrt(2)/2 <= 1 + f < sqrt(2) read
// off the bits of u = 1 + y (rounded), c = (y - (u - 1))/u corrects for that rounding, and
// log(1 + f) = f - f^2/2 + s (f^2/2 + R(s^2)), s = f/(2 + f), with the minimax polynomial R
// (error below 2^-58); k ln 2 is added in two parts. For -0.2929 < y < 0.4142 (k = 0) f is y
// itself and c = 0. The branches are selects; k becomes a double by an exact bit trick rather
// than an integer conversion (which older vector units lack).
#include <cstdint>
#include <cstring>

#include "sphero/core/lane_math.hpp"

namespace sphero {

namespace log1p_detail {
inline constexpr double kLn2Hi = 6.93147180369123816490e-01;  // 0x3fe62e42fee00000
inline constexpr double kLn2Lo = 1.90821492927058770002e-10;  // 0x3dea39ef35793c76
inline constexpr double kLg[7] = {6.666666666666735130e-01, 3.999999999940941908e-01,
                                  2.857142874366239149e-01, 2.222219843214978396e-01,
                                  1.818357216161805012e-01, 1.531383769920937332e-01,
                                  1.479819860511658591e-01};
using lane::bits_of;
using lane::double_of;
}  // namespace log1p_detail

inline double log1p_poly(double y) {
  using namespace log1p_detail;
  const double u = 1 + y;
  // The high word moved so that its exponent field is k + 1023 exactly when u / 2^k is in
  // [sqrt(2)/2, sqrt(2)) (0x3fe6a09e is the high word of sqrt(2)/2).
  const std::uint64_t hu = (bits_of(u) >> 32) + (0x3ff00000 - 0x3fe6a09e);
  const std::uint64_t e = hu >> 20;  // k + 1023, in [0, 2047)
  // (2^52 + e) - (2^52 + 1023) = k exactly.
  const double dk_red = double_of(0x4330000000000000ull | e) - 4503599627371519.0;
  const std::uint64_t hm = (hu & 0x000fffff) + 0x3fe6a09e;
  const double m = double_of((hm << 32) | (bits_of(u) & 0xffffffffull));
  const bool k0 =
      (y > -0.2928932188134524) & (y < 0.41421356237309503);  // 1 + y in [sqrt2/2, sqrt2)
  // musl: c = (k >= 2 ? 1 - (u - y) : y - (u - 1)) / u for k < 54, else 0.
  const double c_num = dk_red >= 2 ? 1 - (u - y) : y - (u - 1);
  const double c_red = dk_red < 54 ? c_num / u : 0.0;
  const double f = k0 ? y : m - 1;
  const double c = k0 ? 0.0 : c_red;
  const double dk = k0 ? 0.0 : dk_red;
  const double hfsq = 0.5 * f * f;
  const double s = f / (2 + f);
  const double z = s * s, w = z * z;
  const double t1 = w * (kLg[1] + w * (kLg[3] + w * kLg[5]));
  const double t2 = z * (kLg[0] + w * (kLg[2] + w * (kLg[4] + w * kLg[6])));
  const double R = t2 + t1;
  return s * (hfsq + R) + (dk * kLn2Lo + c) - hfsq + f + dk * kLn2Hi;
}

}  // namespace sphero
