#pragma once
// atan2 without branches or library calls, so that a loop of it vectorises: a sample takes
// thousands (contact ends on caps, particle angles, stretch means), and libm's atan2 was a
// quarter of a sample's time. Finite arguments; signs, signed zeros and quadrants as std::atan2;
// within 2 ulp of it (test_atan2).
//
// t = min(|x|, |y|) / max(|x|, |y|) in [0, 1] is reduced as atan t = atan c + atan r with
// c = 0, 1/2 or 1 and r = (t - c)/(1 + t c), |r| <= 7/16 (t - c is exact); atan r is fdlibm's
// minimax polynomial for that range (s_atan.c, error below 2^-58). The octant and quadrant add
// a multiple of pi/2: v = q + sign atan c + sign atan r, with q + sign atan c summed exactly
// (two-sum; the build's -ffp-contract=off keeps it exact) and its low parts added to atan r.
#include <cmath>

namespace sphero {

namespace atan2_detail {
inline constexpr double kAtanHalfHi = 4.63647609000806093515e-01;  // atan(1/2), high and low
inline constexpr double kAtanHalfLo = 2.26987774529616870924e-17;
inline constexpr double kAtanOneHi = 7.85398163397448278999e-01;  // atan(1) = pi/4
inline constexpr double kAtanOneLo = 3.06161699786838301793e-17;
inline constexpr double kHalfPiHi = 1.57079632679489655800e+00;
inline constexpr double kHalfPiLo = 6.12323399573676603587e-17;
inline constexpr double kPiHi = 3.14159265358979311600e+00;
inline constexpr double kPiLo = 1.22464679914735317720e-16;
// atan r = r - r (z P(z^2) + z^2 Q(z^2)), z = r^2 (fdlibm's aT).
inline constexpr double kAt[11] = {
    3.33333333333329318027e-01,  -1.99999999998764832476e-01, 1.42857142725034663711e-01,
    -1.11111104054623557880e-01, 9.09088713343650656196e-02,  -7.69187620504482999495e-02,
    6.66107313738753120669e-02,  -5.83357013379057348645e-02, 4.97687799461593236017e-02,
    -3.65315727442169155270e-02, 1.62858201153657823623e-02};
}  // namespace atan2_detail

inline double atan2_poly(double y, double x) {
  using namespace atan2_detail;
  const double ax = std::abs(x), ay = std::abs(y);
  const bool swap = ay > ax;                    // the octant beyond pi/4: pi/2 - atan t
  const bool xneg = std::copysign(1.0, x) < 0;  // signbit, in a form that vectorises
  const double num = swap ? ax : ay, den = swap ? ay : ax;
  const double t = den > 0 ? num / den : 0.0;  // (0, 0) as (0, +-1)
  const bool mid = t >= 0.4375, high = t >= 0.6875;
  const double c = high ? 1.0 : (mid ? 0.5 : 0.0);
  const double r = (t - c) / (1.0 + t * c);
  const double z = r * r, w = z * z;
  const double s1 =
      z * (kAt[0] + w * (kAt[2] + w * (kAt[4] + w * (kAt[6] + w * (kAt[8] + w * kAt[10])))));
  const double s2 = w * (kAt[1] + w * (kAt[3] + w * (kAt[5] + w * (kAt[7] + w * kAt[9]))));
  const double atan_r = r - r * (s1 + s2);
  // v = q + sign (atan c + atan r): (0, +), (pi/2, -) beyond the diagonal, (pi, -) for x < 0,
  // (pi/2, +) for both.
  const double sign = xneg == swap ? 1.0 : -1.0;
  const double q_hi = swap ? kHalfPiHi : (xneg ? kPiHi : 0.0);
  const double q_lo = swap ? kHalfPiLo : (xneg ? kPiLo : 0.0);
  const double c_hi = high ? kAtanOneHi : (mid ? kAtanHalfHi : 0.0);
  const double c_lo = high ? kAtanOneLo : (mid ? kAtanHalfLo : 0.0);
  const double b = sign * c_hi;
  const double s = q_hi + b, bb = s - q_hi, e = (q_hi - (s - bb)) + (b - bb);  // s + e = q_hi + b
  const double v = s + ((e + (q_lo + sign * c_lo)) + sign * atan_r);
  return std::copysign(v, y);
}

}  // namespace sphero
