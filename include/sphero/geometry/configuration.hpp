#pragma once
// A configuration: the box and every particle's position, orientation and shape.
// Orientation is carried as the spine's unit vector u = (cos theta, sin theta), updated by
// rotation each step (recomputing cos/sin of every angle each stage would cost more than the
// pair loop); theta itself is kept unwrapped for the spin and for output.
#include <cstddef>
#include <vector>

#include "sphero/geometry/box.hpp"
#include "sphero/geometry/shape.hpp"

namespace sphero {

struct Configuration {
  Box box;
  std::vector<double> x, y;    // centre of mass; y from the box centre
  std::vector<double> ux, uy;  // unit spine direction
  std::vector<double> theta;   // unwrapped orientation angle
  std::vector<double> R, A;    // cap radius and spine half-length

  std::size_t size() const { return x.size(); }
  Shape shape(std::size_t i) const { return {R[i], A[i]}; }
  void resize(std::size_t n) {
    x.resize(n), y.resize(n), ux.resize(n), uy.resize(n), theta.resize(n), R.resize(n), A.resize(n);
  }
  void set_angle(std::size_t i, double th);  // sets theta and u consistently
  double total_area() const;
  double packing_fraction() const { return total_area() / (box.L * box.L); }
  // Wraps every position into the central cell (after a step, or after loading).
  void wrap_all();
  double max_reach() const;  // max over particles of A + R
  double max_A() const;
  double max_R() const;
};

// Bidisperse set-up of SPEC section 1: N/2 small (R = 0.5) and N/2 big (R = 0.5 * ratio), all with
// A = alpha R; L^2 = sum(Area) / phi. Particles are ordered small first.
Configuration make_bidisperse(std::size_t N, double alpha, double phi, double size_ratio);

}  // namespace sphero
