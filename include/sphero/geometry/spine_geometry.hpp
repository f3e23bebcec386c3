#pragma once
// Shortest distance between two spines (segments) in 2D, with closest points, the crossing
// test, and the overlap stretch used by the side-to-side rule: the scalar, branchy form that the
// neighbour list and the geometry tests use; the forces and contacts use the branch-free
// include/sphero/forces/pair_law.hpp (tests compare the two).
//
// Conventions: spine i is r_i + s u_i, s in [-A_i, A_i]; spine j is r_j + t u_j. Everything is
// relative to r_j (already the nearest image): d = r_i - r_j.

#include <cmath>

namespace sphero {

struct SpinePair {
  double dx, dy;    // d = r_i - r_j (nearest image)
  double uix, uiy;  // unit spine direction of i
  double ujx, ujy;  // unit spine direction of j
  double Ai, Aj;    // spine half-lengths
};

struct ClosestPoints {
  double r = 0;   // shortest spine-spine distance (0 when the spines cross)
  double s = 0;   // P_i = r_i + s u_i
  double t = 0;   // P_j = r_j + t u_j
  double wx = 0;  // P_i - P_j
  double wy = 0;
  bool crossed = false;  // the spines intersect (X-shaped, T-shaped, collinear overlap, r ~ 0)
};

// Spines closer than kCrossingTolerance times the pair's length scale 1 + |dx| + |dy| + A_i + A_j
// touch to numerical accuracy and count as crossed. Touching (T-shaped, end to end) and collinear
// overlaps give a four-candidate distance that is zero only in exact arithmetic: after rounding it
// is ~1e-16 of the length scale, never exactly 0 at a generic orientation, and its direction
// (the contact normal) is noise. The 1 (the unit of length, 2 R_small) covers disks, whose d itself
// carries the rounding of the positions (~1e-16 L): coincident disks moved to a Lees-Edwards image
// end up ~1e-15 apart. 1e-12 is thousands of ulp of the length scale, far above that rounding and
// far below any physical gap (a contact this deep has r/d ~ 1e-12).
inline constexpr double kCrossingTolerance = 1e-12;
inline double crossing_distance(const SpinePair& p) {
  return kCrossingTolerance * (1.0 + std::abs(p.dx) + std::abs(p.dy) + p.Ai + p.Aj);
}

// In 2D, for spines that do not cross, the shortest distance is the smallest of the four
// endpoint-to-segment distances. The crossing test comes first: that formula returns a
// spurious positive distance for an X-shaped crossing. The spines properly cross exactly when
// |u_j x d| < A_i |u_i x u_j| and |u_i x d| < A_j |u_i x u_j| (opposite orientation signs of the
// two ends of each spine relative to the other's line); touching and collinear overlaps give a
// four-candidate distance of 0 up to rounding and are caught by r <= crossing_distance(p).
ClosestPoints closest_points(const SpinePair& p);

// Distance from point (px, py) (relative to the centre of a spine with direction (ux, uy) and
// half-length A) to that spine; also returns the parameter of the foot point.
double point_segment_distance(double px, double py, double ux, double uy, double A, double& t);

// The part [lo, hi] of spine i covered by the projection of spine j onto i's axis, clipped to
// [-A_i, A_i]. Each end is an end of spine i (clipped) or the projection of an end of spine j;
// end_distance_* is the distance from that spine end to the other spine, which decides whether
// the flat sides overlap (side-to-side contact).
struct Stretch {
  double lo = 0, hi = 0;
  double end_distance_lo = 0, end_distance_hi = 0;
  bool empty() const { return !(lo < hi); }
};
Stretch overlap_on_i(const SpinePair& p);
// The same seen from j (spine j covered by the projection of spine i).
Stretch overlap_on_j(const SpinePair& p);

// Swap the roles of i and j (d -> -d).
inline SpinePair swapped(const SpinePair& p) {
  return {-p.dx, -p.dy, p.ujx, p.ujy, p.uix, p.uiy, p.Aj, p.Ai};
}

}  // namespace sphero
