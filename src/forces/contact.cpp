#include "sphero/forces/contact.hpp"

#include <cmath>

namespace sphero {

ContactStatus evaluate_contact(const SpinePair& p, double Ri, double Rj, Contact& out) {
  const ClosestPoints cp = closest_points(p);
  if (cp.crossed) return ContactStatus::Crossed;
  const double d = Ri + Rj;
  if (!(cp.r < d)) return ContactStatus::Apart;

  Contact c;
  c.d = d;
  c.r = cp.r;
  c.s = cp.s;
  c.t = cp.t;
  double wx = cp.wx, wy = cp.wy;

  // Side-to-side: the flat sides overlap along a stretch, both of its ends within d of the
  // other spine. SPEC section 1 states the rule from spine i (the projection of j onto i); taken
  // literally it depends on which particle is labelled i (the projection of j onto i can be empty
  // while that of i onto j is not: 6-20% of dense contacts at alpha 0.25-4). We apply it from both
  // spines and call the contact side-to-side when either view says so, so types do not depend on
  // labels.
  c.on_i = overlap_on_i(p);
  c.on_j = overlap_on_j(p);
  auto flat_overlap = [d](const Stretch& st) {
    return !st.empty() && st.end_distance_lo < d && st.end_distance_hi < d;
  };
  if (flat_overlap(c.on_i) || flat_overlap(c.on_j)) {
    c.type = ContactType::SideToSide;
    const double sin_ij = p.uix * p.ujy - p.uiy * p.ujx;
    if (std::abs(sin_ij) < kParallelSin && !c.on_i.empty() && !c.on_j.empty()) {
      c.parallel_midpoint = true;
      c.s = 0.5 * (c.on_i.lo + c.on_i.hi);
      c.t = 0.5 * (c.on_j.lo + c.on_j.hi);
      wx = p.dx + c.s * p.uix - c.t * p.ujx;
      wy = p.dy + c.s * p.uiy - c.t * p.ujy;
      c.r = std::sqrt(wx * wx + wy * wy);
      if (c.r <= crossing_distance(p)) return ContactStatus::Crossed;
    }
  } else {
    const bool end_i = std::abs(c.s) >= p.Ai, end_j = std::abs(c.t) >= p.Aj;
    c.type = (end_i && end_j) ? ContactType::TipToTip : ContactType::TipToSide;
  }
  c.on_flat_i = std::abs(c.s) < p.Ai;
  c.on_flat_j = std::abs(c.t) < p.Aj;

  c.nx = wx / c.r;
  c.ny = wy / c.r;
  const double overlap = 1.0 - c.r / d;
  const double fmag = overlap / d;
  c.fx = fmag * c.nx;
  c.fy = fmag * c.ny;
  c.energy = 0.5 * overlap * overlap;
  // Contact point relative to r_i and to r_j.
  const double back = Ri / d * c.r;
  c.arm_ix = c.s * p.uix - back * c.nx;
  c.arm_iy = c.s * p.uiy - back * c.ny;
  c.arm_jx = p.dx + c.arm_ix;
  c.arm_jy = p.dy + c.arm_iy;
  c.torque_i = c.arm_ix * c.fy - c.arm_iy * c.fx;
  c.torque_j = -(c.arm_jx * c.fy - c.arm_jy * c.fx);
  out = c;
  return ContactStatus::Touching;
}

}  // namespace sphero
