// Rotation of the spine unit vectors (dynamics/heun_integrator.hpp): the small-angle polynomial
// and the sin/cos fallback of rotate_all against the exact rotation.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sphero/dynamics/heun_integrator.hpp"

namespace sphero {
namespace {

TEST(Rotation, RotateAllMatchesTheExactRotationForSmallAndLargeAngles) {
  const std::vector<double> angles = {0.0,  1e-12, -3e-7, 0.01, -0.049, 0.0499,
                                      0.05, -0.06, 0.3,   -2.0, 3.1};
  const std::size_t n = angles.size();
  std::vector<double> ux(n), uy(n), ox(n), oy(n);
  for (std::size_t i = 0; i < n; ++i)
    ux[i] = std::cos(0.3 + double(i)), uy[i] = std::sin(0.3 + double(i));
  rotate_all(ux.data(), uy.data(), angles.data(), ox.data(), oy.data(), n);
  for (std::size_t i = 0; i < n; ++i) {
    const double th = 0.3 + double(i) + angles[i];
    // The polynomial's omitted terms are below 1e-22; the bound is the rounding of th itself
    // (a sum of numbers up to ~13, one ulp ~2e-15) plus a few ulp of the rotation.
    EXPECT_NEAR(ox[i], std::cos(th), 4e-15) << angles[i];
    EXPECT_NEAR(oy[i], std::sin(th), 4e-15) << angles[i];
    double sx = ux[i], sy = uy[i];
    rotate_unit(sx, sy, angles[i]);
    EXPECT_EQ(sx, ox[i]) << "rotate_unit and rotate_all agree bit for bit, angle " << angles[i];
    EXPECT_EQ(sy, oy[i]);
  }
}

// Rotating (1, 0) gives (cos a, sin a) directly, so the polynomial is checked to the ulp over its
// whole range |a| < 0.05 (an error in its last kept term would show at ~1e-15).
TEST(Rotation, SmallAnglePolynomialIsExactToTheUlp) {
  for (int k = -1000; k <= 1000; ++k) {
    const double a = 0.0499999 * k / 1000.0;
    double ux = 1, uy = 0;
    rotate_unit(ux, uy, a);
    EXPECT_NEAR(ux, std::cos(a), 2.5e-16) << a;
    EXPECT_NEAR(uy, std::sin(a), 2e-17) << a;
  }
}

TEST(Rotation, RepeatedSmallRotationsKeepUnitLength) {
  double ux = 1, uy = 0, th = 0;
  for (int k = 0; k < 1000000; ++k) {
    const double a = 2e-4 * std::sin(1e-3 * k);
    rotate_unit(ux, uy, a);
    th += a;
  }
  EXPECT_NEAR(ux * ux + uy * uy, 1.0, 1e-15);
  EXPECT_NEAR(std::atan2(uy, ux), th, 1e-10);
}

}  // namespace
}  // namespace sphero
