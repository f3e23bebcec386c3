// log1p_poly against std::log1p in ulp: just above -1, across the reduction's boundaries
// (1 + y = sqrt(2)/2 and sqrt(2), where k changes) and its powers of two, tiny and large
// arguments, random mantissas and exponents; exact at 0 and for |y| < 2^-54 (log1p y = y); the
// same bits from a loop that vectorises as from single calls.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "rng.hpp"
#include "sphero/core/log1p.hpp"
#include "ulps.hpp"

namespace sphero {
namespace {

using test::same_bits;
using test::ulps;

std::int64_t worst_ulps(const std::vector<double>& ys) {
  std::int64_t worst = 0;
  for (const double y : ys) {
    const double got = log1p_poly(y), want = std::log1p(y);
    const std::int64_t u = ulps(got, want);
    EXPECT_LE(u, 1) << "log1p(" << y << ") = " << got << ", std " << want;
    worst = std::max(worst, u);
  }
  return worst;
}

TEST(Log1pPoly, WithinOneUlpOfStdLog1p) {
  test::Rng rng(71);
  std::vector<double> ys;
  for (int k = 0; k < 400000; ++k) {
    switch (k % 4) {
      case 0:  // just above -1: 1 + y down to 2^-50
        ys.push_back(-1 + std::ldexp(rng.uniform(1, 2), -1 - int(rng.index(50))));
        break;
      case 1:  // small, both signs: 2^-80 .. 1
        ys.push_back(rng.uniform(-1, 1) * std::ldexp(1.0, -int(rng.index(80))));
        break;
      case 2:  // large: up to 2^200
        ys.push_back(rng.uniform(1, 2) * std::ldexp(1.0, int(rng.index(200))));
        break;
      default:  // the range of the stretch means, (-1, 16]
        ys.push_back(rng.uniform(-0.999, 16));
    }
  }
  const std::int64_t worst = worst_ulps(ys);
  EXPECT_EQ(worst, 1);  // the comparison sees rounding (it is not vacuous)
}

TEST(Log1pPoly, ReductionBoundariesZeroAndTinyArguments) {
  // 1 + y at sqrt(2)/2 and sqrt(2) (the select between f = y and the reduced f), at powers of
  // two (k changes) and their neighbours.
  std::vector<double> ys;
  for (const double edge : {std::sqrt(0.5) - 1, std::sqrt(2.0) - 1, 1.0, 3.0, 7.0, 1023.0, -0.5,
                            -0.75, std::ldexp(1.0, 53) - 1, std::ldexp(1.0, 54)})
    for (int step = -3; step <= 3; ++step) {
      double v = edge;
      for (int s = 0; s < std::abs(step); ++s)
        v = std::nextafter(v, step > 0 ? std::numeric_limits<double>::infinity() : -1.0);
      ys.push_back(v);
    }
  EXPECT_LE(worst_ulps(ys), 1);
  EXPECT_TRUE(same_bits(log1p_poly(0.0), 0.0));
  for (const double y : {1e-17, -1e-17, 5e-300, -5e-300, 4.9e-324})
    EXPECT_EQ(log1p_poly(y), y) << y;
}

[[gnu::noinline]] double one_call(double y) {
  return log1p_poly(y);
}

void many(const double* __restrict y, double* __restrict out, std::size_t n) {
  for (std::size_t k = 0; k < n; ++k) out[k] = log1p_poly(y[k]);
}

TEST(Log1pPoly, ALoopGivesTheBitsOfSingleCalls) {
  test::Rng rng(72);
  const std::size_t n = 4099;
  std::vector<double> y(n), out(n);
  for (std::size_t k = 0; k < n; ++k)
    y[k] = k % 3 ? rng.uniform(-0.99, 16) : rng.uniform(-1, 1) * 1e-9;
  many(y.data(), out.data(), n);
  for (std::size_t k = 0; k < n; ++k) ASSERT_TRUE(same_bits(out[k], one_call(y[k]))) << k;
}

}  // namespace
}  // namespace sphero
