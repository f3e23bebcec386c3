#pragma once
// Shape of one 2D spherocylinder: a rectangle 2A x 2R with two semicircular caps of radius R.
// alpha = A/R is the asphericity; alpha = 0 is a disk.
#include <cmath>

namespace sphero {

inline constexpr double kPi = 3.14159265358979323846;

struct Shape {
  double R = 0.5;  // cap radius
  double A = 0.0;  // half-length of the spine

  double alpha() const { return R > 0 ? A / R : 0.0; }
  // Area = R^2 (pi + 4 alpha)
  double area() const { return R * R * (kPi + 4.0 * alpha()); }
  // Perimeter Lp = 2 pi R + 4 A
  double perimeter() const { return 2.0 * kPi * R + 4.0 * A; }
  // Sum of the moment-of-inertia eigenvalues per unit area (paper, Appendix):
  // I = R^2 (3 pi + 24 a + 6 pi a^2 + 8 a^3) / (6 (pi + 4 a))
  double inertia_sum() const {
    const double a = alpha();
    return R * R * (3 * kPi + 24 * a + 6 * kPi * a * a + 8 * a * a * a) / (6 * (kPi + 4 * a));
  }
  // Difference of the eigenvalues per unit area: dI = a R^2 (4 + 3 pi a + 4 a^2) / (3 (pi + 4 a))
  double inertia_difference() const {
    const double a = alpha();
    return a * R * R * (4 + 3 * kPi * a + 4 * a * a) / (3 * (kPi + 4 * a));
  }
  // Anisotropy e = dI / I of the rotational drag, in [0, 1).
  double anisotropy() const { return inertia_difference() / inertia_sum(); }
  // Fraction of the perimeter on the flat sides: 4A / (2 pi R + 4A) = 1 / (1 + pi / (2 alpha)).
  double flat_fraction() const { return 4.0 * A / perimeter(); }
};

// Isolated particle in shear (Jeffery-like tumbling), from dtheta/dt = -gdot (1 - e cos 2theta)/2.
// Orientation density P(theta) = sqrt(1 - e^2) / (pi (1 - e cos 2 theta)) on [0, pi).
inline double isolated_orientation_density(double e, double theta) {
  return std::sqrt(1 - e * e) / (kPi * (1 - e * std::cos(2 * theta)));
}
// Mean spin <dtheta/dt> / gdot = -sqrt(1 - e^2) / 2.
inline double isolated_mean_spin(double e) {
  return -0.5 * std::sqrt(1 - e * e);
}
// Strain for half a turn: 2 pi / sqrt(1 - e^2).
inline double isolated_half_turn_strain(double e) {
  return 2 * kPi / std::sqrt(1 - e * e);
}
// Nematic order of the isolated density: S2 = (1 - sqrt(1 - e^2)) / e (0 for a disk).
inline double isolated_nematic_order(double e) {
  return e > 0 ? (1 - std::sqrt(1 - e * e)) / e : 0.0;
}

}  // namespace sphero
