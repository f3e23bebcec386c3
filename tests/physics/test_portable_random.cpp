// The tests' own random numbers (tests/support/rng.hpp), which every seeded test relies on: the
// uniform deviates are exact functions of the standard engine's bits, and the normal deviates are
// N(0, 1) and the same sequence everywhere.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "rng.hpp"

namespace sphero {
namespace {

TEST(TestRng, UniformIsTheStandardEnginesBitsTimesTwoToMinus53) {
  // The standard fixes the 10000th output of mt19937_64 with its default seed 5489.
  test::Rng rng(5489);
  double u = 0;
  for (int k = 0; k < 10000; ++k) u = rng.uniform();
  EXPECT_EQ(u, double(9981545732273789042ULL >> 11) * 0x1.0p-53);
}

TEST(TestRng, NormalSequenceIsTheDocumentedPolarMethod) {
  // From a separate implementation of mt19937_64 (checked against the value above) and of the
  // polar method, in Python. 1e-15: the last bit of log may differ between C libraries.
  const double want[6] = {0x1.f044db830627cp-2,  0x1.447c891d355edp+0, -0x1.377743b6de7adp+0,
                          -0x1.b878eb425be45p-1, 0x1.64ef4ccebcf44p-1, 0x1.b52b327974835p-4};
  test::Rng rng(2024);
  for (const double w : want) EXPECT_NEAR(rng.normal(), w, 1e-15 * std::abs(w));
  test::Rng a(7), b(7);
  EXPECT_EQ(a.normal(), b.normal());
  test::Rng c = a;  // a copy continues with the same deviates, kept spare included
  EXPECT_EQ(a.normal(), c.normal());
  EXPECT_EQ(a.normal(), c.normal());
  test::Rng d(7);
  d.normal();
  EXPECT_EQ(b.normal(3.0, 0.5), 3.0 + 0.5 * d.normal());  // the second deviate of seed 7 in both
}

TEST(TestRng, StatisticalNormalHasTheMomentsAndDistributionOfNZeroOne) {
  // 10^6 deviates; each bound is 5 standard deviations of its estimate.
  const int n = 1000000;
  test::Rng rng(11);
  std::vector<double> z(n);
  for (double& v : z) v = rng.normal();
  double m1 = 0, m2 = 0, m4 = 0, pair = 0;
  for (int k = 0; k < n; ++k) {
    m1 += z[k], m2 += z[k] * z[k], m4 += std::pow(z[k], 4);
    if (k % 2) pair += z[k - 1] * z[k];  // the two deviates of one point in the disk
  }
  m1 /= n, m2 /= n, m4 /= n, pair /= n / 2;
  EXPECT_NEAR(m1, 0, 5 / std::sqrt(double(n)));
  EXPECT_NEAR(m2, 1, 5 * std::sqrt(2.0 / n));   // var z^2 = 2
  EXPECT_NEAR(m4, 3, 5 * std::sqrt(96.0 / n));  // var z^4 = 105 - 9
  EXPECT_NEAR(pair, 0, 5 / std::sqrt(n / 2.0));
  for (const double x : {-3.0, -2.0, -1.0, -0.3, 0.0, 0.5, 1.5, 2.5}) {
    double below = 0;
    for (const double v : z) below += v < x;
    const double p = 0.5 * std::erfc(-x / std::sqrt(2.0));
    EXPECT_NEAR(below / n, p, 5 * std::sqrt(p * (1 - p) / n)) << x;
  }
}

}  // namespace
}  // namespace sphero
