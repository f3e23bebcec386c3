#pragma once
// Shortest distance between two spines (segments) in 2D, with closest points, the crossing
// test, and the overlap stretch used by the side-to-side rule: the scalar, branchy form
// (closest_points, the start-up relaxation's and the geometry tests'), and the branch-free
// SpineApproach that the pair law and the neighbour list run in vectorised loops (tests compare
// the two).
//
// Conventions: spine i is r_i + s u_i, s in [-A_i, A_i]; spine j is r_j + t u_j. Everything is
// relative to r_j (already the nearest image): d = r_i - r_j.

#include <cmath>

#include "sphero/core/lane_math.hpp"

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

// The same closest approach without branches, for loops over lanes of pairs that vectorise (the
// pair law, pair_law.hpp, and the neighbour list's distance test run it): the squared distances
// of the four candidates (the end s = +A_i / -A_i of i against spine j, the end t = +A_j / -A_j
// of j against spine i) and their foot points, the closest candidate (ties go to the earlier),
// its points s, t, w = P_i - P_j and r = |w|, and the crossing test of closest_points.
// find() runs in two halves, candidates() and distance(), which a loop over lanes may run in two
// loops (evaluate_lanes): the same operations, the same bits.
struct SpineApproach {
  double q_ip = 0, q_in = 0, q_jp = 0, q_jn = 0;
  double t_ip = 0, t_in = 0, s_jp = 0, s_jn = 0;
  double sin_ij = 0, cos_ij = 0;
  double s = 0, t = 0, wx = 0, wy = 0, q = 0, r = 0;  // q = r^2
  bool x_cross = false;  // the spines cross in an X (the first part of crossed)
  bool crossed = false;  // the spines cross (X), touch (T, end to end) or overlap collinear

  SPHERO_ALWAYS_INLINE void find(const SpinePair& p) {
    candidates(p);
    distance(p);
  }

  // The X-crossing test, the four candidates and the closest of them (s, t, w, q).
  SPHERO_ALWAYS_INLINE void candidates(const SpinePair& p) {
    using lane::clamp;
    const double dx = p.dx, dy = p.dy, uix = p.uix, uiy = p.uiy, ujx = p.ujx, ujy = p.ujy;
    const double Ai = p.Ai, Aj = p.Aj;
    sin_ij = fmadd(uix, ujy, -(uiy * ujx));
    cos_ij = fmadd(uix, ujx, uiy * ujy);
    const double asin = std::abs(sin_ij);
    const double cj = fmadd(ujx, dy, -(ujy * dx));  // u_j x d
    const double ci = fmadd(uix, dy, -(uiy * dx));  // u_i x d
    x_cross = (std::abs(cj) < Ai * asin) & (std::abs(ci) < Aj * asin);
    const double dj = fmadd(dx, ujx, dy * ujy);  // d . u_j
    const double di = fmadd(dx, uix, dy * uiy);  // d . u_i
    // The ends of each spine relative to r_j: d +- A_i u_i, and of j: +- A_j u_j.
    const double aix = Ai * uix, aiy = Ai * uiy, ajx = Aj * ujx, ajy = Aj * ujy;
    t_ip = clamp(fmadd(Ai, cos_ij, dj), -Aj, Aj);
    const double w1x = fmadd(-t_ip, ujx, dx + aix), w1y = fmadd(-t_ip, ujy, dy + aiy);
    q_ip = fmadd(w1x, w1x, w1y * w1y);
    t_in = clamp(fmadd(-Ai, cos_ij, dj), -Aj, Aj);
    const double w2x = fmadd(-t_in, ujx, dx - aix), w2y = fmadd(-t_in, ujy, dy - aiy);
    q_in = fmadd(w2x, w2x, w2y * w2y);
    s_jp = clamp(fmadd(Aj, cos_ij, -di), -Ai, Ai);
    const double w3x = fmadd(s_jp, uix, dx - ajx), w3y = fmadd(s_jp, uiy, dy - ajy);
    q_jp = fmadd(w3x, w3x, w3y * w3y);
    s_jn = clamp(fmadd(-Aj, cos_ij, -di), -Ai, Ai);
    const double w4x = fmadd(s_jn, uix, dx + ajx), w4y = fmadd(s_jn, uiy, dy + ajy);
    q_jn = fmadd(w4x, w4x, w4y * w4y);
    q = q_ip;
    s = Ai, t = t_ip, wx = w1x, wy = w1y;
    const bool b2 = q_in < q;
    q = b2 ? q_in : q, s = b2 ? -Ai : s, t = b2 ? t_in : t, wx = b2 ? w2x : wx, wy = b2 ? w2y : wy;
    const bool b3 = q_jp < q;
    q = b3 ? q_jp : q, s = b3 ? s_jp : s, t = b3 ? Aj : t, wx = b3 ? w3x : wx, wy = b3 ? w3y : wy;
    const bool b4 = q_jn < q;
    q = b4 ? q_jn : q, s = b4 ? s_jn : s, t = b4 ? -Aj : t, wx = b4 ? w4x : wx, wy = b4 ? w4y : wy;
  }

  // The distance r of the closest candidate and the whole crossing test.
  SPHERO_ALWAYS_INLINE void distance(const SpinePair& p) {
    r = std::sqrt(q);
    crossed = x_cross | (r <= crossing_distance(p));
  }
};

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
