#include "sphero/geometry/spine_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace sphero {

double point_segment_distance(double px, double py, double ux, double uy, double A, double& t) {
  t = std::clamp(px * ux + py * uy, -A, A);
  const double ex = px - t * ux, ey = py - t * uy;
  return std::sqrt(ex * ex + ey * ey);
}

ClosestPoints closest_points(const SpinePair& p) {
  ClosestPoints c;
  const double sin_ij = p.uix * p.ujy - p.uiy * p.ujx;
  const double cj = p.ujx * p.dy - p.ujy * p.dx;  // u_j x d
  const double ci = p.uix * p.dy - p.uiy * p.dx;  // u_i x d
  if (std::abs(cj) < p.Ai * std::abs(sin_ij) && std::abs(ci) < p.Aj * std::abs(sin_ij)) {
    c.crossed = true;
    return c;
  }
  double best = INFINITY;
  // Ends of i against spine j.
  for (const double s : {p.Ai, -p.Ai}) {
    double t;
    const double px = p.dx + s * p.uix, py = p.dy + s * p.uiy;
    const double dist = point_segment_distance(px, py, p.ujx, p.ujy, p.Aj, t);
    if (dist < best) best = dist, c.s = s, c.t = t;
  }
  // Ends of j against spine i (relative to r_i: r_j + t u_j - r_i = -d + t u_j).
  for (const double t : {p.Aj, -p.Aj}) {
    double s;
    const double px = -p.dx + t * p.ujx, py = -p.dy + t * p.ujy;
    const double dist = point_segment_distance(px, py, p.uix, p.uiy, p.Ai, s);
    if (dist < best) best = dist, c.s = s, c.t = t;
  }
  c.wx = p.dx + c.s * p.uix - c.t * p.ujx;
  c.wy = p.dy + c.s * p.uiy - c.t * p.ujy;
  c.r = std::sqrt(c.wx * c.wx + c.wy * c.wy);
  if (c.r <= crossing_distance(p)) {  // touching or collinear overlap, to rounding
    c.crossed = true;
    c.r = c.wx = c.wy = 0;
  }
  return c;
}

Stretch overlap_on_i(const SpinePair& p) {
  Stretch st;
  const double cosij = p.uix * p.ujx + p.uiy * p.ujy;
  const double centre = -(p.dx * p.uix + p.dy * p.uiy);  // r_j projected on i's axis
  const double half = p.Aj * std::abs(cosij);
  // The end of j that projects lowest on i's axis.
  const double t_lo = cosij >= 0 ? -p.Aj : p.Aj;
  const double lo_raw = centre - half, hi_raw = centre + half;
  double unused;
  if (lo_raw <= -p.Ai) {
    st.lo = -p.Ai;
    st.end_distance_lo = point_segment_distance(p.dx - p.Ai * p.uix, p.dy - p.Ai * p.uiy, p.ujx,
                                                p.ujy, p.Aj, unused);
  } else {
    st.lo = lo_raw;
    st.end_distance_lo = point_segment_distance(-p.dx + t_lo * p.ujx, -p.dy + t_lo * p.ujy, p.uix,
                                                p.uiy, p.Ai, unused);
  }
  if (hi_raw >= p.Ai) {
    st.hi = p.Ai;
    st.end_distance_hi = point_segment_distance(p.dx + p.Ai * p.uix, p.dy + p.Ai * p.uiy, p.ujx,
                                                p.ujy, p.Aj, unused);
  } else {
    st.hi = hi_raw;
    st.end_distance_hi = point_segment_distance(-p.dx - t_lo * p.ujx, -p.dy - t_lo * p.ujy, p.uix,
                                                p.uiy, p.Ai, unused);
  }
  return st;
}

Stretch overlap_on_j(const SpinePair& p) {
  return overlap_on_i(swapped(p));
}

}  // namespace sphero
