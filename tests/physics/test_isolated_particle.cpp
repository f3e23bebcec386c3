// An isolated particle in the host shear flow (SPEC section 4): it moves with the flow and tumbles
// with dtheta/dt = -gdot f(theta), f = (1 - e cos 2theta)/2, e = dI/I. Integrated with the real
// HeunIntegrator and checked against the closed-form results: half-turn strain
// 2 pi / sqrt(1 - e^2), mean spin -sqrt(1 - e^2)/2, orientation density
// P(theta) = sqrt(1 - e^2) / (pi (1 - e cos 2theta)). Isolated motion depends only on strain, so
// the tests run at a large gdot. Also: the Lees-Edwards wrap of a particle that leaves through the
// top, and the wrapped strain coordinate against the total strain.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <vector>

#include "sphero/dynamics/heun_integrator.hpp"
#include "sphero/geometry/neighbor_list.hpp"
#include "sphero/geometry/shape.hpp"
#include "sphero/measure/sampler.hpp"

namespace sphero {
namespace {

// A configuration built by hand: particles of radius R[k] at (x[k], y[k]) with angle th[k], all
// with asphericity alpha, in a box of side L.
Configuration hand_built(double L, double alpha, const std::vector<double>& R,
                         const std::vector<double>& x, const std::vector<double>& y,
                         const std::vector<double>& th) {
  Configuration c;
  c.resize(R.size());
  c.box.L = L;
  c.box.gamma = 0;
  for (std::size_t k = 0; k < R.size(); ++k) {
    c.R[k] = R[k];
    c.A[k] = alpha * R[k];
    c.x[k] = x[k];
    c.y[k] = y[k];
    c.set_angle(k, th[k]);
  }
  return c;
}

double anisotropy(double alpha) {
  return Shape{0.5, 0.5 * alpha}.anisotropy();
}

// Strain at which theta has decreased by pi from its start, located between two steps by cubic
// Hermite interpolation with the exact slopes dtheta/dgamma = -f(theta) (interpolation error
// O(Delta^4), far below the Heun error O(Delta^2) it is meant to expose).
double half_turn_strain(double alpha, double gdot, double dt, double theta0) {
  const double L = 30;
  Configuration c = hand_built(L, alpha, {0.5}, {3.0}, {1.7}, {theta0});
  IntegratorParams p;
  p.gdot = gdot;
  p.dt = dt;
  HeunIntegrator h(p, c);
  const double e = anisotropy(alpha);
  auto slope = [e](double th) { return -0.5 * (1 - e * std::cos(2 * th)); };
  const double target = theta0 - kPi, D = gdot * dt;
  double prev = theta0, prev_strain = 0;
  for (long long s = 0; s < 10000000; ++s) {
    h.step();
    const double th = h.configuration().theta[0];
    if (th <= target) {
      // Find u in [0, 1] with Hermite(u) = target by bisection.
      const double m0 = slope(prev) * D, m1 = slope(th) * D;
      auto H = [&](double u) {
        const double u2 = u * u, u3 = u2 * u;
        return (2 * u3 - 3 * u2 + 1) * prev + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * th +
               (u3 - u2) * m1;
      };
      double lo = 0, hi = 1;
      for (int it = 0; it < 100; ++it) {
        const double mid = 0.5 * (lo + hi);
        (H(mid) > target ? lo : hi) = mid;
      }
      return prev_strain + 0.5 * (lo + hi) * D;
    }
    prev = th;
    prev_strain = h.strain();
  }
  return NAN;
}

class IsolatedTumbling : public ::testing::TestWithParam<double> {};

TEST_P(IsolatedTumbling, HalfTurnStrainMatchesJefferyPeriodWithSecondOrderError) {
  const double alpha = GetParam(), e = anisotropy(alpha);
  const double exact = 2 * kPi / std::sqrt(1 - e * e);
  ASSERT_NEAR(isolated_half_turn_strain(e), exact, 1e-12 * exact);
  // Strain per step 2e-3 and 1e-3 (gdot = 0.1, dt = 0.02 and 0.01).
  const double T1 = half_turn_strain(alpha, 0.1, 0.02, 0.3);
  const double T2 = half_turn_strain(alpha, 0.1, 0.01, 0.3);
  const double err1 = std::abs(T1 - exact), err2 = std::abs(T2 - exact);
  std::cout << "alpha " << alpha << ": half-turn strain " << T1 << " (exact " << exact << ", error "
            << err1 << " at strain step 2e-3, " << err2 << " at 1e-3)\n";
  // Heun's global error is C T Delta^2 with C built from f' f'' terms, all bounded by e^2 < 1 with
  // coefficients ~1/6 (measured C = 0.04 at alpha = 4): C <= 0.25 gives 1e-6 T at Delta = 2e-3.
  EXPECT_LT(err1, 1e-6 * exact);
  // Second order: halving the step divides the error by about 4 (Euler would give 2). Skipped
  // when the error is already at rounding level (alpha = 0: f is constant, Heun is exact).
  if (err1 > 1e-10 * exact) {
    EXPECT_GT(err1 / err2, 3.5);
    EXPECT_LT(err1 / err2, 4.5);
  }
}

// Every step observed (the sampler's spin column and theta), over a whole number k of
// half-turns, so that time averages of the periodic motion are exact up to the discreteness.
struct Trajectory {
  std::vector<double> theta;  // folded into [0, pi)
  std::vector<double> spin;   // Sampler column: (dtheta/dt)/gdot
  double e = 0, T = 0, D = 0;
  long long steps = 0;
};

Trajectory long_trajectory(double alpha, int half_turns) {
  const double gdot = 0.1, dt = 0.02;
  Trajectory t;
  t.e = anisotropy(alpha);
  t.T = 2 * kPi / std::sqrt(1 - t.e * t.e);
  t.D = gdot * dt;
  Configuration c = hand_built(30, alpha, {0.7}, {10.0}, {-4.0}, {1.1});
  IntegratorParams p;
  p.gdot = gdot;
  p.dt = dt;
  HeunIntegrator h(p, c);
  Sampler smp(h.mobility(), gdot, alpha, ContactMeasurementOptions{});
  t.steps = std::llround(half_turns * t.T / t.D);
  for (long long s = 0; s < t.steps; ++s) {
    double th = std::fmod(h.configuration().theta[0], kPi);
    if (th < 0) th += kPi;
    t.theta.push_back(th);
    h.step(&smp);
  }
  t.spin = smp.series().column("spin");
  // The unwrapped angle and the rotated unit vector agree after ~10^5 steps.
  const Configuration& f = h.configuration();
  EXPECT_NEAR(std::remainder(std::atan2(f.uy[0], f.ux[0]) - f.theta[0], 2 * kPi), 0.0, 1e-9);
  EXPECT_NEAR(f.ux[0] * f.ux[0] + f.uy[0] * f.uy[0], 1.0, 1e-14);
  return t;
}

TEST_P(IsolatedTumbling, MeanSpinAndOrientationDensity) {
  const double alpha = GetParam();
  const Trajectory t = long_trajectory(alpha, 10);
  ASSERT_EQ(t.spin.size(), std::size_t(t.steps));
  double mean = 0;
  for (double w : t.spin) mean += w;
  mean /= double(t.spin.size());
  const double exact = -0.5 * std::sqrt(1 - t.e * t.e);
  ASSERT_NEAR(isolated_mean_spin(t.e), exact, 1e-15);
  std::cout << "alpha " << alpha << ": <dtheta/dt>/gdot = " << mean << " (exact " << exact << ")\n";
  // Sampled over k half-turns up to a fraction of one step: |error| <= max|spin| D / (k T), plus
  // the Heun error of the period (< 1e-6 relative, see above).
  EXPECT_NEAR(mean, exact, 2 * t.D / (10 * t.T) + 1e-6 * std::abs(exact));

  // Orientation histogram: 36 bins on [0, pi). Each half-turn passes every bin once and puts
  // within +-1 of (dwell strain / D) samples there, so each bin's probability mass is within
  // k / n = D / T of the exact mass (plus the step left over at the end).
  const int nb = 36;
  std::vector<double> h(nb, 0.0);
  for (double th : t.theta) h[std::min(nb - 1, int(th / (kPi / nb)))] += 1.0 / double(t.steps);
  double worst = 0;
  for (int b = 0; b < nb; ++b) {
    // Exact mass: Simpson's rule on P over the bin (P is smooth; 200 panels: error < 1e-12).
    const double a = b * kPi / nb, w = kPi / nb;
    const int m = 200;
    double mass = 0;
    for (int k = 0; k <= m; ++k) {
      const double wk = (k == 0 || k == m) ? 1 : (k % 2 ? 4 : 2);
      mass += wk * isolated_orientation_density(t.e, a + w * k / m);
    }
    mass *= w / (3 * m);
    // The closed form of the density, independently: sqrt(1-e^2) / (pi (1 - e cos 2theta)).
    const double mid = a + 0.5 * w;
    ASSERT_NEAR(isolated_orientation_density(t.e, mid),
                std::sqrt(1 - t.e * t.e) / (kPi * (1 - t.e * std::cos(2 * mid))), 1e-14);
    worst = std::max(worst, std::abs(h[b] - mass));
    EXPECT_NEAR(h[b], mass, 2 * t.D / t.T) << "bin " << b << " alpha " << alpha;
  }
  std::cout << "alpha " << alpha << ": max |histogram mass - exact| = " << worst << " (allowed "
            << 2 * t.D / t.T << ")\n";
}

INSTANTIATE_TEST_SUITE_P(Alphas, IsolatedTumbling, ::testing::Values(0.0, 1.0, 4.0));

TEST(IsolatedParticle, MovesWithTheHostFlowAtConstantY) {
  // Six particles (both sizes, alpha = 4) in rows 10 apart (more than 2 (A + R)_max = 7, also
  // across the Lees-Edwards boundary), so no pair ever touches.
  const double L = 60, alpha = 4, gdot = 0.2, dt = 0.02;
  const std::vector<double> y = {-25, -15, -5, 5, 15, 25};
  const std::vector<double> x0 = {1, 12, 30, 41, 59.5, 7};
  Configuration c =
      hand_built(L, alpha, {0.5, 0.7, 0.5, 0.7, 0.5, 0.7}, x0, y, {0, 0.5, 1, 1.5, 2, 3});
  ASSERT_GE(L, NeighborList::min_box_length(c.max_reach(), 0.3));
  IntegratorParams p;
  p.gdot = gdot;
  p.dt = dt;
  HeunIntegrator h(p, c);
  const int steps = 5000;  // strain 20: the outer rows travel 500 = 8 box lengths
  for (int s = 0; s < steps; ++s) h.step();
  const Configuration& f = h.configuration();
  for (std::size_t k = 0; k < y.size(); ++k) {
    EXPECT_EQ(f.y[k], y[k]) << k;  // no force: vy = 0 exactly
    double d = f.x[k] - (x0[k] + gdot * y[k] * dt * steps);
    d -= L * std::round(d / L);
    // 5000 additions of gdot y dt to x ~ 60 round to ~5000 * 60 * 1.1e-16.
    EXPECT_NEAR(d, 0.0, 1e-10) << k;
    EXPECT_GE(f.x[k], 0.0);
    EXPECT_LT(f.x[k], L);
  }
}

TEST(IsolatedParticle, StrainCoordinateWrapsWhileTotalStrainGrows) {
  Configuration c = hand_built(30, 1.0, {0.5}, {3}, {2}, {0.4});
  c.box.gamma = 0.37;
  IntegratorParams p;
  p.gdot = 1.0;
  p.dt = 0.02;
  HeunIntegrator h(p, c);
  int wraps = 0;
  double prev = c.box.gamma;
  for (int s = 1; s <= 250; ++s) {  // total strain 5: five wraps
    h.step();
    const double g = h.configuration().box.gamma;
    EXPECT_GT(g, -0.5);
    EXPECT_LE(g, 0.5);
    if (g < prev) ++wraps;
    prev = g;
    EXPECT_NEAR(h.strain(), 0.02 * s, 1e-12);
    EXPECT_EQ(h.steps(), s);
    // gamma = gamma0 + strain modulo 1 (the sum of 250 increments rounds at ~1e-14).
    EXPECT_NEAR(std::remainder(g - (0.37 + h.strain()), 1.0), 0.0, 1e-12);
  }
  EXPECT_EQ(wraps, 5);
  EXPECT_NEAR(h.strain(), 5.0, 1e-12);
}

TEST(IsolatedParticle, LeesEdwardsWrapAtTheTopShiftsXByMinusGammaL) {
  // Two disks stacked vertically just below the top edge, overlapping by 0.05: the repulsion
  // pushes the upper one (0.025 in all) through the top, where it must re-enter at the bottom with
  // x -= gamma_new L (gamma after the step), x wrapped into [0, L).
  const double L = 20, gdot = 0.1, dt = 0.02;
  Configuration c =
      hand_built(L, 0.0, {0.5, 0.5}, {19.9, 19.9}, {L / 2 - 0.005, L / 2 - 0.955}, {0, 0});
  c.box.gamma = 0.3;
  IntegratorParams p;
  p.gdot = gdot;
  p.dt = dt;
  HeunIntegrator h(p, c);
  bool wrapped = false;
  for (int s = 0; s < 200 && !wrapped; ++s) {
    const Configuration before = h.configuration();
    h.step();
    const Configuration& a = h.configuration();
    const double g = a.box.gamma;
    // Non-affine displacement of a step: at most dt F_max / Area, F_max = 0.05 (overlap / d),
    // plus the change of the affine step over it; 2e-3 covers both.
    const double tol = 2e-3;
    if (a.y[0] < before.y[0] - L / 2) {
      wrapped = true;
      EXPECT_GE(a.y[0], -L / 2);
      EXPECT_NEAR(a.y[0], before.y[0] - L, 2e-3);  // |vy| dt <= 0.05 / (pi/4) * 0.02 = 1.3e-3
      double dx = a.x[0] - (before.x[0] + dt * gdot * before.y[0] - g * L);
      dx -= L * std::round(dx / L);
      EXPECT_NEAR(dx, 0.0, tol);
      // With the old gamma the shift would be off by gdot dt L = 0.04, far beyond tol.
      ASSERT_LT(tol, 0.1 * gdot * dt * L);
      EXPECT_GE(a.x[0], 0.0);
      EXPECT_LT(a.x[0], L);
      // The pair's nearest-image separation is continuous through the wrap.
      double bx = before.x[0] - before.x[1], by = before.y[0] - before.y[1];
      before.box.nearest_image(bx, by);
      double ax = a.x[0] - a.x[1], ay = a.y[0] - a.y[1];
      a.box.nearest_image(ax, ay);
      // Relative motion in a step: dt (gdot |dy| + 2 F_max / Area) < 5e-3.
      EXPECT_NEAR(ax, bx, 5e-3);
      EXPECT_NEAR(ay, by, 5e-3);
    } else {
      EXPECT_LT(a.y[0], L / 2);
    }
  }
  EXPECT_TRUE(wrapped) << "the upper disk never crossed the top edge";
}

}  // namespace
}  // namespace sphero
