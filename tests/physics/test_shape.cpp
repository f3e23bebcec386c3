// Shape of one spherocylinder (area, perimeter, moments of inertia, flat fraction), the isolated
// particle's tumbling formulas, the Lees-Edwards box and the bidisperse set-up.
//
// The shape checks integrate numerically over a polygon whose vertices are found by bisection
// along rays from the centre using nothing but the definition of a spherocylinder (the points
// within R of the spine), so they are independent of every closed-form expression in shape.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstddef>
#include <vector>

#include "random_configs.hpp"
#include "sphero/geometry/box.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/geometry/shape.hpp"

namespace sphero {
namespace {

struct NumericShape {
  double area = 0, perimeter = 0, flat_length = 0;
  double jxx = 0, jyy = 0;  // integrals of x^2 and y^2 over the area, body frame (spine along x)
};

// Polygon through M boundary points at equally spaced polar angles. Each vertex is the boundary
// point on its ray, found by 60 bisection steps on "distance to the spine <= R" (bracket
// (A + R + 1) 2^-60 < 1e-17, below rounding).
NumericShape polygon_integrals(double R, double A, int M) {
  auto inside = [&](double px, double py) {
    const double cx = std::min(A, std::max(-A, px));
    return std::hypot(px - cx, py) <= R;
  };
  std::vector<test::Vec> v(static_cast<std::size_t>(M));
  for (int k = 0; k < M; ++k) {
    const double phi = 2 * kPi * k / M;
    const double c = std::cos(phi), s = std::sin(phi);
    double lo = 0, hi = A + R + 1;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (inside(mid * c, mid * s) ? lo : hi) = mid;
    }
    v[static_cast<std::size_t>(k)] = {lo * c, lo * s};
  }
  NumericShape out;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const test::Vec a = v[k], b = v[(k + 1) % v.size()];
    const double cr = a.x * b.y - b.x * a.y;
    out.area += 0.5 * cr;
    out.jxx += cr * (a.x * a.x + a.x * b.x + b.x * b.x) / 12;
    out.jyy += cr * (a.y * a.y + a.y * b.y + b.y * b.y) / 12;
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    out.perimeter += len;
    // Part of the edge over the flat sides (|x| <= A), by linear interpolation in x.
    const double xlo = std::min(a.x, b.x), xhi = std::max(a.x, b.x);
    if (xhi > xlo) {
      const double covered = std::max(0.0, std::min(xhi, A) - std::max(xlo, -A));
      out.flat_length += len * covered / (xhi - xlo);
    } else if (std::abs(a.x) <= A) {
      out.flat_length += len;
    }
  }
  return out;
}

// An inscribed polygon misses ~ (chord/R)^2/12 of a curved boundary: the error of every integral
// falls like M^-2 (checked: 4x per doubling). Richardson extrapolation (4 Q(2M) - Q(M))/3 removes
// that term; what remains (from the curvature jumps where caps meet flat sides) is < 2e-9 relative
// at M = 8192 for alpha <= 4, and < 1e-12 for alpha <= 1.
NumericShape integrate_shape(double R, double A, int M) {
  const NumericShape a = polygon_integrals(R, A, M), b = polygon_integrals(R, A, 2 * M);
  auto rich = [](double qa, double qb) { return (4 * qb - qa) / 3; };
  NumericShape o;
  o.area = rich(a.area, b.area);
  o.perimeter = rich(a.perimeter, b.perimeter);
  o.flat_length = rich(a.flat_length, b.flat_length);
  o.jxx = rich(a.jxx, b.jxx);
  o.jyy = rich(a.jyy, b.jyy);
  return o;
}

class ShapeVsQuadrature : public ::testing::TestWithParam<double> {};

TEST_P(ShapeVsQuadrature, AreaPerimeterInertiaFlatFraction) {
  const double alpha = GetParam();
  for (const double R : {0.5, 0.7}) {
    const Shape sh{R, alpha * R};
    // Quadrature error < 2e-9 relative (see integrate_shape); a wrong coefficient in any formula
    // changes the value by far more than the 1e-8 allowed.
    const NumericShape q = integrate_shape(R, alpha * R, 8192);
    const double tol = 1e-8;
    EXPECT_NEAR(sh.area(), q.area, tol * q.area) << "alpha=" << alpha << " R=" << R;
    EXPECT_NEAR(sh.perimeter(), q.perimeter, tol * q.perimeter);
    const double I = (q.jxx + q.jyy) / q.area;
    const double dI = std::abs(q.jyy - q.jxx) / q.area;
    EXPECT_NEAR(sh.inertia_sum(), I, tol * I) << "alpha=" << alpha;
    EXPECT_NEAR(sh.inertia_difference(), dI, tol * I) << "alpha=" << alpha;
    EXPECT_NEAR(sh.anisotropy(), dI / I, 2 * tol);
    // Flat-side fraction: the numeric one against the formula 1/(1 + pi/(2 alpha)), and
    // flat_fraction() against the formula to rounding.
    const double formula = alpha > 0 ? 1.0 / (1.0 + kPi / (2 * alpha)) : 0.0;
    EXPECT_NEAR(q.flat_length / q.perimeter, formula, tol);
    EXPECT_NEAR(sh.flat_fraction(), formula, 1e-15);
    EXPECT_NEAR(sh.alpha(), alpha, 1e-15);
  }
}

INSTANTIATE_TEST_SUITE_P(Alphas, ShapeVsQuadrature, ::testing::Values(0.0, 0.01, 1.0, 4.0));

TEST(Shape, DiskHasNoInertiaDifference) {
  for (const double R : {0.5, 0.7}) {
    const Shape disk{R, 0.0};
    EXPECT_EQ(disk.inertia_difference(), 0.0);
    EXPECT_EQ(disk.anisotropy(), 0.0);
    EXPECT_EQ(disk.flat_fraction(), 0.0);
    EXPECT_NEAR(disk.inertia_sum(), R * R / 2, 1e-16);  // disk: (1/A) int r^2 dA = R^2/2
    EXPECT_NEAR(disk.area(), kPi * R * R, 1e-15);
  }
  // A very small alpha is continuous with the disk.
  const Shape nearly{0.5, 0.5 * 1e-9};
  EXPECT_NEAR(nearly.inertia_difference(), 0.0, 1e-9);
  EXPECT_NEAR(nearly.inertia_sum(), 0.125, 1e-9);
}

TEST(Shape, AnisotropyGrowsWithAlphaAndStaysBelowOne) {
  double last = -1;
  for (const double a : {0.0, 0.001, 0.01, 0.1, 0.5, 1.0, 2.0, 4.0, 16.0, 1000.0}) {
    const double e = Shape{0.5, 0.5 * a}.anisotropy();
    EXPECT_GT(e, last) << a;
    EXPECT_LT(e, 1.0) << a;
    last = e;
  }
}

// Isolated tumbling: dtheta/dt = -gdot f(theta), f = (1 - e cos 2 theta)/2. The steady density is
// proportional to 1/f; the half-turn strain is int_0^pi dtheta / f; the mean spin is -pi over that.
// Periodic smooth integrands: the trapezoid rule with 4096 points is exact to rounding for e <= 0.9
// (error ~ e^4096-ish decay of the Fourier coefficients), so 1e-12 is safe.
TEST(IsolatedTumblingFormulas, MatchQuadrature) {
  for (const double alpha : {0.0, 0.01, 1.0, 4.0}) {
    const double e = Shape{0.5, 0.5 * alpha}.anisotropy();
    const int n = 4096;
    const double h = kPi / n;
    double norm = 0, inv_f = 0;
    std::complex<double> m2 = 0;
    for (int k = 0; k < n; ++k) {
      const double th = (k + 0.5) * h;
      const double f = 0.5 * (1 - e * std::cos(2 * th));
      const double P = isolated_orientation_density(e, th);
      norm += P * h;
      inv_f += h / f;
      m2 += P * h * std::polar(1.0, 2 * th);
      EXPECT_NEAR(P * f, std::sqrt(1 - e * e) / (2 * kPi), 1e-14);  // P ~ 1/f
    }
    EXPECT_NEAR(norm, 1.0, 1e-12) << alpha;
    EXPECT_NEAR(isolated_half_turn_strain(e), inv_f, 1e-10 * inv_f) << alpha;
    EXPECT_NEAR(isolated_mean_spin(e), -kPi / inv_f, 1e-12) << alpha;
    EXPECT_NEAR(isolated_nematic_order(e), std::abs(m2), 1e-12) << alpha;
    // Along the flow: <exp(2 i theta)> is real and non-negative.
    EXPECT_NEAR(m2.imag(), 0.0, 1e-12);
    EXPECT_GE(m2.real(), -1e-12);
  }
}

// --- Box ---------------------------------------------------------------------------------------

// Integers m, n with (dx' - dx, dy' - dy) = (n L + m gamma L, m L): the same Lees-Edwards image.
void expect_lattice_translate(const Box& b, double dx, double dy, double dx2, double dy2) {
  const double m = (dy2 - dy) / b.L;
  EXPECT_NEAR(m, std::round(m), 1e-9);
  const double n = (dx2 - dx - std::round(m) * b.gamma * b.L) / b.L;
  EXPECT_NEAR(n, std::round(n), 1e-9) << "dx=" << dx << " dy=" << dy << " gamma=" << b.gamma;
}

TEST(Box, NearestImageIsShortestImage) {
  test::Rng rng(11);
  int checked = 0;
  for (int k = 0; k < 20000; ++k) {
    Box b{rng.uniform(5, 50), rng.gamma()};
    if (k % 10 == 0) b.gamma += rng.chance(0.5) ? 1.0 : -1.0;  // gamma outside (-1/2, 1/2]
    const double dx = rng.uniform(-3, 3) * b.L, dy = rng.uniform(-3, 3) * b.L;
    double ax = dx, ay = dy;
    b.nearest_image(ax, ay);
    expect_lattice_translate(b, dx, dy, ax, ay);
    EXPECT_LE(std::abs(ay), 0.5 * b.L * (1 + 1e-15));
    EXPECT_LE(std::abs(ax), 0.5 * b.L * (1 + 1e-15));
    double nx = dx, ny = dy;
    test::naive_nearest_image(b.L, b.gamma, nx, ny);
    // Where the shortest image is shorter than L/2 (every pair that can interact), the rule
    // k = round(dy/L) ... must find it.
    if (std::hypot(nx, ny) < 0.5 * b.L) {
      ++checked;
      EXPECT_NEAR(ax, nx, 1e-9 * b.L);
      EXPECT_NEAR(ay, ny, 1e-9 * b.L);
    }
  }
  EXPECT_GT(checked, 1000);
}

TEST(Box, WrapKeepsTheSamePointAndLandsInTheCentralCell) {
  test::Rng rng(12);
  for (int k = 0; k < 20000; ++k) {
    const Box b{rng.uniform(5, 50), rng.gamma()};
    const double x = rng.uniform(-2.5, 2.5) * b.L, y = rng.uniform(-2.5, 2.5) * b.L;
    double wx = x, wy = y;
    b.wrap(wx, wy);
    EXPECT_GE(wy, -0.5 * b.L);
    EXPECT_LT(wy, 0.5 * b.L);
    EXPECT_GE(wx, 0.0);
    EXPECT_LT(wx, b.L);
    expect_lattice_translate(b, x, y, wx, wy);
  }
  // Leaving through the top re-enters at the bottom with x -= gamma L.
  const Box b{10.0, 0.25};
  double x = 4.0, y = 5.5;
  b.wrap(x, y);
  EXPECT_DOUBLE_EQ(y, -4.5);
  EXPECT_DOUBLE_EQ(x, 4.0 - 2.5);
  x = 1.0, y = -5.5;  // through the bottom: x += gamma L
  b.wrap(x, y);
  EXPECT_DOUBLE_EQ(y, 4.5);
  EXPECT_DOUBLE_EQ(x, 3.5);
  x = 3.0, y = 5.0;  // y = L/2 belongs to the bottom edge
  b.wrap(x, y);
  EXPECT_DOUBLE_EQ(y, -5.0);
  EXPECT_DOUBLE_EQ(x, 0.5);
  x = 3.0, y = -5.0;  // y = -L/2 stays
  b.wrap(x, y);
  EXPECT_DOUBLE_EQ(y, -5.0);
  EXPECT_DOUBLE_EQ(x, 3.0);
  x = -0.5, y = 0.0;
  b.wrap(x, y);
  EXPECT_DOUBLE_EQ(x, 9.5);
}

TEST(Box, AdvanceStrainStaysInHalfOpenInterval) {
  Box b{10.0, 0.49};
  b.advance_strain(0.02);
  EXPECT_NEAR(b.gamma, -0.49, 1e-15);
  b.gamma = 0.5;  // 1/2 itself is allowed
  b.advance_strain(0.0);
  EXPECT_EQ(b.gamma, 0.5);
  b.gamma = -0.49;
  b.advance_strain(-0.01);
  EXPECT_EQ(b.gamma, 0.5);  // -1/2 is not
  test::Rng rng(13);
  double total = b.gamma;
  for (int k = 0; k < 10000; ++k) {
    const double dg = rng.uniform(-0.3, 0.7);
    b.advance_strain(dg);
    total += dg;
    EXPECT_GT(b.gamma, -0.5);
    EXPECT_LE(b.gamma, 0.5);
    const double wraps = total - b.gamma;
    EXPECT_NEAR(wraps, std::round(wraps), 1e-9);
  }
}

TEST(Configuration, MakeBidisperse) {
  for (const double alpha : {0.0, 0.01, 1.0, 4.0}) {
    const std::size_t N = 64;
    const double phi = 0.85;
    const Configuration c = make_bidisperse(N, alpha, phi, 1.4);
    ASSERT_EQ(c.size(), N);
    double area = 0;
    for (std::size_t i = 0; i < N; ++i) {
      EXPECT_DOUBLE_EQ(c.R[i], i < N / 2 ? 0.5 : 0.7);
      EXPECT_DOUBLE_EQ(c.A[i], alpha * c.R[i]);
      area += c.R[i] * c.R[i] * (kPi + 4 * alpha);
    }
    EXPECT_NEAR(c.box.L * c.box.L, area / phi, 1e-12 * area);
    EXPECT_NEAR(c.packing_fraction(), phi, 1e-14);
    EXPECT_EQ(c.box.gamma, 0.0);
    EXPECT_DOUBLE_EQ(c.max_reach(), 0.7 * (1 + alpha));
    EXPECT_DOUBLE_EQ(c.max_A(), 0.7 * alpha);
    EXPECT_DOUBLE_EQ(c.max_R(), 0.7);
  }
}

TEST(Configuration, SetAngleAndWrapAll) {
  test::Rng rng(14);
  Configuration c = make_bidisperse(16, 1.0, 0.5, 1.4);
  c.box.gamma = 0.3;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double th = rng.uniform(-20, 20);
    c.set_angle(i, th);
    EXPECT_EQ(c.theta[i], th);
    EXPECT_NEAR(std::hypot(c.ux[i], c.uy[i]), 1.0, 1e-15);
    EXPECT_NEAR(std::atan2(c.uy[i], c.ux[i]), std::remainder(th, 2 * kPi), 1e-12);
    c.x[i] = rng.uniform(-2, 3) * c.box.L;
    c.y[i] = rng.uniform(-2, 2) * c.box.L;
  }
  const Configuration before = c;
  c.wrap_all();
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_GE(c.x[i], 0.0);
    EXPECT_LT(c.x[i], c.box.L);
    EXPECT_GE(c.y[i], -0.5 * c.box.L);
    EXPECT_LT(c.y[i], 0.5 * c.box.L);
    expect_lattice_translate(c.box, before.x[i], before.y[i], c.x[i], c.y[i]);
  }
}

}  // namespace
}  // namespace sphero
