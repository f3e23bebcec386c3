#pragma once
// The pair law of two spherocylinders, written once for one lane (in the manner of HOOMD-blue's
// pair evaluators): a struct built from the pair's inputs, evaluated without branches, so that
// the same code is the scalar law (the reference kernel, evaluate_contact) and, called in a loop
// over lane arrays (pair_lanes.hpp), the vectorised blocks of the fast kernel and of the contact
// analysis; every path gets the same bits for the same pair.
//
// i and j touch when the spine distance r < d = R_i + R_j. With P_i = r_i + s u_i and
// P_j = r_j + t u_j the closest points of the spines and n = (P_i - P_j)/r (from j towards i):
//   energy   U = (1/2) (1 - r/d)^2
//   force    F_ij = (1/d)(1 - r/d) n on i, -F_ij on j   (= -dU/dr_i)
//   torques  tau_i = s (u_i x F_ij)_z, tau_j = -t (u_j x F_ij)_z
// (the contact point c = P_i - (R_i/d)(P_i - P_j) lies on the line of F, so these equal
// (c - r_i) x F_ij and (c - r_j) x F_ji). Force points: the closest points of the spines, except
// for side-to-side contacts of spines parallel to numerical accuracy (|sin| < kParallelSin),
// where the force acts at the middle of the overlap on each spine (the closest points are then
// not unique): classify() finds those, apply_midpoint() moves the force points (the force kernels
// send the lanes flagged near_parallel to evaluate_contact, which does both).
// Products are summed by fmadd (core/lane_math.hpp): one rounding where the target has FMA, the
// same in every path of a build.
#include <cmath>

#include "sphero/geometry/box.hpp"
#include "sphero/geometry/spine_geometry.hpp"

namespace sphero {

// |sin(theta_i - theta_j)| below which touching rods may take the midpoint rule.
inline constexpr double kParallelSin = 1e-8;

struct PairLaw : SpineApproach {
  // Inputs: p.dx, p.dy = r_i - r_j (nearest image), directions, half-lengths; cap radii.
  SpinePair p;
  double Ri = 0, Rj = 0;

  // The closest approach (q_*, foot points, s, t, w, r, crossed) is SpineApproach's.
  double d = 0;                // R_i + R_j
  bool touching = false;       // not crossed and r < d
  bool near_parallel = false;  // touching rods with |sin| < kParallelSin: evaluate_contact decides
  // Contact: force on i, torques, energy (zero when not touching).
  double nx = 0, ny = 0, fx = 0, fy = 0, torque_i = 0, torque_j = 0, energy = 0;
  // classify(): the stretches [lo, hi] of spine i covered by the projection of spine j (and the
  // reverse), each end with the distance of the spine end it comes from to the other spine
  // (Stretch of spine_geometry.hpp); the contact type; whether the midpoint rule applies.
  double lo_i = 0, hi_i = 0, end_lo_i = 0, end_hi_i = 0;
  double lo_j = 0, hi_j = 0, end_lo_j = 0, end_hi_j = 0;
  bool side_to_side = false, tip_to_tip = false, midpoint = false;

  PairLaw() = default;
  PairLaw(const SpinePair& pair, double R_i, double R_j) : p(pair), Ri(R_i), Rj(R_j) {}

  SPHERO_ALWAYS_INLINE void evaluate() {
    approach();
    contact();
  }

  // Closest points (SpineApproach), then the contact test.
  SPHERO_ALWAYS_INLINE void approach() {
    find(p);
    touch_test();
  }

  // Whether the spines touch, from the closest approach (find(), or its halves).
  SPHERO_ALWAYS_INLINE void touch_test() {
    d = Ri + Rj;
    touching = !crossed & (r < d);
    near_parallel = touching & (std::abs(sin_ij) < kParallelSin) & (p.Ai > 0.0) & (p.Aj > 0.0);
  }

  // Force, torques and energy at the force points (s, t, w, r) when touching; zeros otherwise.
  // Lanes that do not touch divide by 1 instead of r, so that they stay finite. The force is
  // written F = (d - r) / (d^2 r) w: one division after the square root on the force's path (the
  // normal and the energy, read by the measurements, take their own, which the force-only loops
  // drop). d - r is exact for r >= d/2, i.e. for every contact but the deepest.
  SPHERO_ALWAYS_INLINE void contact() {
    const double rs = touching ? r : 1.0;
    const double gap = d - r;
    const double g = touching ? gap / (d * d * rs) : 0.0;
    fx = g * wx;
    fy = g * wy;
    torque_i = s * fmadd(p.uix, fy, -(p.uiy * fx));
    torque_j = -t * fmadd(p.ujx, fy, -(p.ujy * fx));
    const double inv_r = 1.0 / rs;
    nx = wx * inv_r;
    ny = wy * inv_r;
    const double overlap = gap / d;
    energy = touching ? 0.5 * overlap * overlap : 0.0;
  }

  // Side-to-side: the flat sides overlap along a stretch, both of its ends within d of the other
  // spine. SPEC section 1 states the rule from spine i (the projection of j onto i); taken
  // literally it depends on which particle is labelled i (the projection of j onto i can be empty
  // while that of i onto j is not: 6-20% of dense contacts at alpha 0.25-4). We apply it from both
  // spines and call the contact side-to-side when either view says so, so types do not depend on
  // labels. Every end distance of either stretch is one of the four candidates'. Branch-free, for
  // the contact analysis' blocks; meaningful for touching pairs.
  void classify() {
    const double e_ip = std::sqrt(q_ip), e_in = std::sqrt(q_in);
    const double e_jp = std::sqrt(q_jp), e_jn = std::sqrt(q_jn);
    const bool aligned = cos_ij >= 0;  // the end of the other spine that projects lowest is -A'
    const double acos = std::abs(cos_ij);
    // On i: the projection of j, centre -d.u_i, half A_j |cos|.
    const double ci = -(p.dx * p.uix + p.dy * p.uiy), hi_raw_i = ci + p.Aj * acos;
    const double lo_raw_i = ci - p.Aj * acos;
    const bool clip_lo_i = lo_raw_i <= -p.Ai, clip_hi_i = hi_raw_i >= p.Ai;
    lo_i = clip_lo_i ? -p.Ai : lo_raw_i;
    end_lo_i = clip_lo_i ? e_in : (aligned ? e_jn : e_jp);
    hi_i = clip_hi_i ? p.Ai : hi_raw_i;
    end_hi_i = clip_hi_i ? e_ip : (aligned ? e_jp : e_jn);
    // On j: the same of the swapped pair (its centre written as there: signed zeros).
    const double cj = -((-p.dx) * p.ujx + (-p.dy) * p.ujy), hi_raw_j = cj + p.Ai * acos;
    const double lo_raw_j = cj - p.Ai * acos;
    const bool clip_lo_j = lo_raw_j <= -p.Aj, clip_hi_j = hi_raw_j >= p.Aj;
    lo_j = clip_lo_j ? -p.Aj : lo_raw_j;
    end_lo_j = clip_lo_j ? e_jn : (aligned ? e_in : e_ip);
    hi_j = clip_hi_j ? p.Aj : hi_raw_j;
    end_hi_j = clip_hi_j ? e_jp : (aligned ? e_ip : e_in);
    const bool open_i = lo_i < hi_i, open_j = lo_j < hi_j;
    side_to_side =
        (open_i & (end_lo_i < d) & (end_hi_i < d)) | (open_j & (end_lo_j < d) & (end_hi_j < d));
    tip_to_tip = !side_to_side & (std::abs(s) >= p.Ai) & (std::abs(t) >= p.Aj);
    midpoint = side_to_side & near_parallel & open_i & open_j;
  }

  // The midpoint rule: the force points at the middle of both stretches (after classify(), where
  // midpoint is set). The contact stays touching unless the spines now touch to rounding.
  void apply_midpoint() {
    s = 0.5 * (lo_i + hi_i);
    t = 0.5 * (lo_j + hi_j);
    wx = p.dx + s * p.uix - t * p.ujx;
    wy = p.dy + s * p.uiy - t * p.ujy;
    r = std::sqrt(wx * wx + wy * wy);
    crossed = r <= crossing_distance(p);
    touching = !crossed;
    contact();
  }
};

}  // namespace sphero
