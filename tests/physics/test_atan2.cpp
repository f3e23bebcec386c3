// atan2_poly against std::atan2 in ulp over the whole plane (random directions and magnitudes,
// independent random exponents), at signed zeros, on the axes and diagonals (the octant
// boundaries) and on both sides of the reduction's breakpoints 7/16 and 11/16; and the same
// bits from a loop that vectorises as from single calls.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "rng.hpp"
#include "sphero/core/atan2.hpp"
#include "ulps.hpp"

namespace sphero {
namespace {

using test::same_bits;
using test::ulps;

// Worst ulp distance over (y, x) pairs; ASSERTs signs and zeros exactly.
std::int64_t worst_ulps(const std::vector<double>& ys, const std::vector<double>& xs) {
  std::int64_t worst = 0;
  for (std::size_t k = 0; k < ys.size(); ++k) {
    const double got = atan2_poly(ys[k], xs[k]), want = std::atan2(ys[k], xs[k]);
    EXPECT_EQ(std::signbit(got), std::signbit(want)) << ys[k] << " " << xs[k];
    if (want == 0) {
      EXPECT_TRUE(same_bits(got, want)) << ys[k] << " " << xs[k];
      continue;
    }
    const std::int64_t u = ulps(got, want);
    EXPECT_LE(u, 2) << "atan2(" << ys[k] << ", " << xs[k] << ") = " << got << ", std " << want;
    worst = std::max(worst, u);
  }
  return worst;
}

TEST(Atan2Poly, WithinTwoUlpOfStdAtan2OverThePlane) {
  test::Rng rng(97);
  std::vector<double> ys, xs;
  for (int k = 0; k < 400000; ++k) {
    if (k % 2 == 0) {  // a direction of the whole circle at magnitudes 2^-500 .. 2^500
      const double phi = rng.uniform(-M_PI, M_PI), r = std::ldexp(1.0, int(rng.index(1001)) - 500);
      ys.push_back(r * std::sin(phi)), xs.push_back(r * std::cos(phi));
    } else {  // independent mantissas, signs and exponents (ratios that underflow included)
      const auto any = [&] {
        const double m = rng.uniform(1, 2) * (rng.chance(0.5) ? 1 : -1);
        return std::ldexp(m, int(rng.index(2001)) - 1000);
      };
      ys.push_back(any()), xs.push_back(any());
    }
  }
  const std::int64_t worst = worst_ulps(ys, xs);
  EXPECT_LE(worst, 2);
  EXPECT_GE(worst, 1);  // the comparison sees rounding (it is not vacuous)
}

TEST(Atan2Poly, SignedZerosAxesDiagonalsAndBreakpoints) {
  // Zeros and axes: exact.
  const double z = 0.0, mz = -0.0;
  for (const double y : {z, mz})
    for (const double x : {z, mz, 1.5, -1.5, 1e-300, -1e300})
      EXPECT_TRUE(same_bits(atan2_poly(y, x), std::atan2(y, x))) << y << " " << x;
  for (const double y : {2.0, -2.0, 1e-310, -1e300})
    for (const double x : {z, mz}) EXPECT_EQ(atan2_poly(y, x), std::atan2(y, x)) << y << " " << x;
  EXPECT_EQ(atan2_poly(1, 0), M_PI / 2);
  EXPECT_EQ(atan2_poly(0, -1), M_PI);
  // The diagonals (the octant boundaries) and their neighbours, the breakpoints of the
  // reduction (t = 7/16, 11/16) and their neighbours, in all four quadrants and both octants.
  std::vector<double> ys, xs;
  for (const double scale : {1.0, 3.0, 1e-200, 7e150})
    for (const double t : {1.0, 0.4375, 0.6875})
      for (const int step : {-2, -1, 0, 1, 2}) {
        double v = t * scale;
        for (int s = 0; s < std::abs(step); ++s) v = std::nextafter(v, step > 0 ? 2 * v : 0.0);
        for (const double sy : {1.0, -1.0})
          for (const double sx : {1.0, -1.0}) {
            ys.push_back(sy * v), xs.push_back(sx * scale);  // t below the diagonal
            ys.push_back(sy * scale), xs.push_back(sx * v);  // and mirrored beyond it
          }
      }
  EXPECT_LE(worst_ulps(ys, xs), 2);
  for (const double sy : {1.0, -1.0})
    for (const double sx : {1.0, -1.0})
      EXPECT_EQ(atan2_poly(sy * 5.0, sx * 5.0), std::atan2(sy * 5.0, sx * 5.0));  // pi/4, 3 pi/4
}

// Single calls through a function the compiler cannot see into the loop.
[[gnu::noinline]] double one_call(double y, double x) {
  return atan2_poly(y, x);
}

void many(const double* __restrict y, const double* __restrict x, double* __restrict out,
          std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) out[k] = atan2_poly(y[k], x[k]);
}

TEST(Atan2Poly, ALoopGivesTheBitsOfSingleCalls) {
  test::Rng rng(98);
  const std::size_t n = 4099;
  std::vector<double> y(n), x(n), out(n);
  for (std::size_t k = 0; k < n; ++k) {
    y[k] = rng.uniform(-3, 3), x[k] = rng.uniform(-3, 3);
    if (k % 17 == 0) y[k] = k % 2 ? x[k] : -x[k];  // diagonals
    if (k % 19 == 0) x[k] = k % 2 ? 0.0 : -0.0;    // axes
  }
  many(y.data(), x.data(), out.data(), n);
  for (std::size_t k = 0; k < n; ++k) ASSERT_TRUE(same_bits(out[k], one_call(y[k], x[k]))) << k;
}

}  // namespace
}  // namespace sphero
