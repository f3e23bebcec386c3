#pragma once
// Square L x L box, periodic in x, Lees-Edwards in y: the image one box up is shifted by
// +gamma L in x. y is measured from the box centre, -L/2 <= y < L/2, so the host flow
// gdot y xhat has zero mean.
#include <cmath>

#include "sphero/core/lane_math.hpp"

namespace sphero {

struct Box {
  double L = 1.0;
  double gamma = 0.0;  // Lees-Edwards strain coordinate, kept in (-1/2, 1/2]

  // Nearest image of the displacement (dx, dy) = r_i - r_j: k = round(dy/L); dy -= k L;
  // dx -= k gamma L; dx -= L round(dx/L).
  void nearest_image(double& dx, double& dy) const {
    const double k = std::nearbyint(dy / L);
    dy -= k * L;
    dx -= k * gamma * L;
    dx -= L * std::nearbyint(dx / L);
  }

  // Bring a position into the central cell: leaving through the top re-enters at the bottom
  // with x -= gamma L (and the reverse); then x modulo L into [0, L).
  void wrap(double& x, double& y) const {
    const double half = 0.5 * L;
    if (y >= half || y < -half) {
      const double k = std::floor((y + half) / L);
      y -= k * L;
      x -= k * gamma * L;
      if (y >= half) y -= L, x -= gamma * L;  // rounding at the edge
    }
    x -= L * std::floor(x / L);
    if (x >= L) x -= L;
  }

  // Advance the strain coordinate by dgamma, keeping it in (-1/2, 1/2].
  void advance_strain(double dgamma) {
    gamma += dgamma;
    while (gamma > 0.5) gamma -= 1.0;
    while (gamma <= -0.5) gamma += 1.0;
  }
};

// The Lees-Edwards nearest image with the box's constants taken once: Box::nearest_image with
// the divisions by L as products with 1/L and gamma L rounded once (the same image; dx differs
// from Box's in the last bit only for a pair more than one box apart in y).
struct ImageFrame {
  double L = 1, invL = 1, gL = 0;
  ImageFrame() = default;
  explicit ImageFrame(const Box& b) : L(b.L), invL(1.0 / b.L), gL(b.gamma * b.L) {}
  // (dx, dy) = r_i - r_j becomes its nearest image. The products are exact for the |k| <= 1 of
  // any listed pair, so the fused forms give the bits of dy -= k L etc. in fewer instructions.
  void nearest_image(double& dx, double& dy) const {
    const double k = lane::round_even(dy * invL);
    dy = fmadd(-k, L, dy);
    dx = fmadd(-k, gL, dx);
    dx = fmadd(-L, lane::round_even(dx * invL), dx);
  }
};

}  // namespace sphero
