#include "sphero/forces/contact.hpp"

#include <algorithm>
#include <cmath>

namespace sphero {

namespace {

// point_segment_distance (spine_geometry.cpp), inlined: the same arithmetic, so the same bits.
inline double segment_distance(double px, double py, double ux, double uy, double A, double& t) {
  t = std::clamp(px * ux + py * uy, -A, A);
  const double ex = px - t * ux, ey = py - t * uy;
  return std::sqrt(ex * ex + ey * ey);
}

// overlap_on_i for a pair given by the projection of the other spine onto this one (centre,
// half) and the distances of the four ends, which closest_points already computed: every end
// distance of either stretch is one of them (the same expressions, bit for bit).
//   own_lo / own_hi: this spine's end at -A / +A against the other spine;
//   other_neg / other_pos: the other spine's end at -A' / +A' against this spine.
inline Stretch overlap_from_ends(double centre, double half, double A, bool aligned, double own_lo,
                                 double own_hi, double other_neg, double other_pos) {
  Stretch st;
  const double lo_raw = centre - half, hi_raw = centre + half;
  // The other spine's end that projects lowest is -A' when the spines are aligned (cos >= 0).
  if (lo_raw <= -A) {
    st.lo = -A, st.end_distance_lo = own_lo;
  } else {
    st.lo = lo_raw, st.end_distance_lo = aligned ? other_neg : other_pos;
  }
  if (hi_raw >= A) {
    st.hi = A, st.end_distance_hi = own_hi;
  } else {
    st.hi = hi_raw, st.end_distance_hi = aligned ? other_pos : other_neg;
  }
  return st;
}

}  // namespace

ContactStatus evaluate_contact(const SpinePair& p, double Ri, double Rj, Contact& out) {
  // closest_points(p), overlap_on_i(p) and overlap_on_j(p) fused: the four end-to-spine
  // distances are computed once and shared (the results are bit-identical to the separate
  // functions; tests pin them).
  const double sin_ij = p.uix * p.ujy - p.uiy * p.ujx;
  const double cj = p.ujx * p.dy - p.ujy * p.dx;  // u_j x d
  const double ci = p.uix * p.dy - p.uiy * p.dx;  // u_i x d
  if (std::abs(cj) < p.Ai * std::abs(sin_ij) && std::abs(ci) < p.Aj * std::abs(sin_ij))
    return ContactStatus::Crossed;
  // Ends of i against spine j, ends of j against spine i (relative to r_i), in closest_points'
  // order (it decides ties).
  double t_ip, t_in, s_jp, s_jn;
  const double d_ip =
      segment_distance(p.dx + p.Ai * p.uix, p.dy + p.Ai * p.uiy, p.ujx, p.ujy, p.Aj, t_ip);
  const double d_in =
      segment_distance(p.dx + (-p.Ai) * p.uix, p.dy + (-p.Ai) * p.uiy, p.ujx, p.ujy, p.Aj, t_in);
  const double d_jp =
      segment_distance(-p.dx + p.Aj * p.ujx, -p.dy + p.Aj * p.ujy, p.uix, p.uiy, p.Ai, s_jp);
  const double d_jn =
      segment_distance(-p.dx + (-p.Aj) * p.ujx, -p.dy + (-p.Aj) * p.ujy, p.uix, p.uiy, p.Ai, s_jn);
  double best = INFINITY, s = 0, t = 0;
  if (d_ip < best) best = d_ip, s = p.Ai, t = t_ip;
  if (d_in < best) best = d_in, s = -p.Ai, t = t_in;
  if (d_jp < best) best = d_jp, s = s_jp, t = p.Aj;
  if (d_jn < best) best = d_jn, s = s_jn, t = -p.Aj;
  double wx = p.dx + s * p.uix - t * p.ujx;
  double wy = p.dy + s * p.uiy - t * p.ujy;
  const double r = std::sqrt(wx * wx + wy * wy);
  if (r <= crossing_distance(p)) return ContactStatus::Crossed;  // touching or collinear overlap
  const double d = Ri + Rj;
  if (!(r < d)) return ContactStatus::Apart;

  Contact c;
  c.d = d;
  c.r = r;
  c.s = s;
  c.t = t;

  // Side-to-side: the flat sides overlap along a stretch, both of its ends within d of the
  // other spine. SPEC section 1 states the rule from spine i (the projection of j onto i); taken
  // literally it depends on which particle is labelled i (the projection of j onto i can be empty
  // while that of i onto j is not: 6-20% of dense contacts at alpha 0.25-4). We apply it from both
  // spines and call the contact side-to-side when either view says so, so types do not depend on
  // labels.
  const double cosij = p.uix * p.ujx + p.uiy * p.ujy;
  const bool aligned = cosij >= 0;
  // overlap_on_j is overlap_on_i of the swapped pair; its centre is written as there (signed
  // zeros).
  c.on_i = overlap_from_ends(-(p.dx * p.uix + p.dy * p.uiy), p.Aj * std::abs(cosij), p.Ai, aligned,
                             d_in, d_ip, d_jn, d_jp);
  c.on_j = overlap_from_ends(-((-p.dx) * p.ujx + (-p.dy) * p.ujy), p.Ai * std::abs(cosij), p.Aj,
                             aligned, d_jn, d_jp, d_in, d_ip);
  auto flat_overlap = [d](const Stretch& st) {
    return !st.empty() && st.end_distance_lo < d && st.end_distance_hi < d;
  };
  if (flat_overlap(c.on_i) || flat_overlap(c.on_j)) {
    c.type = ContactType::SideToSide;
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
