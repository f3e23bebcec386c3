#pragma once
// Test support: an independent (deliberately naive) implementation of 2D segment geometry to
// check the code under test against, and generators of random spine pairs and random
// configurations from the portable Rng of rng.hpp.
//
// Nothing here calls the geometry code under test (closest_points, overlap_on_i,
// Box::nearest_image): the checks would otherwise compare the code with itself.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "rng.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/geometry/spine_geometry.hpp"

namespace sphero::test {

struct Vec {
  double x = 0, y = 0;
};
inline Vec operator+(Vec a, Vec b) {
  return {a.x + b.x, a.y + b.y};
}
inline Vec operator-(Vec a, Vec b) {
  return {a.x - b.x, a.y - b.y};
}
inline Vec operator*(double s, Vec a) {
  return {s * a.x, s * a.y};
}
inline double dot(Vec a, Vec b) {
  return a.x * b.x + a.y * b.y;
}
inline double cross(Vec a, Vec b) {
  return a.x * b.y - a.y * b.x;
}
inline double norm(Vec a) {
  return std::sqrt(dot(a, a));
}

// --- Independent segment geometry -------------------------------------------------------------

// Foot of point p on segment [a, b]: returns the parameter lambda in [0, 1] and the distance.
inline double naive_point_segment(Vec p, Vec a, Vec b, double& lambda) {
  const Vec ab = b - a;
  const double l2 = dot(ab, ab);
  lambda = l2 > 0 ? std::min(1.0, std::max(0.0, dot(p - a, ab) / l2)) : 0.0;
  return norm(p - (a + lambda * ab));
}

// Segments [a, b] and [c, d] share a point (proper crossing, touching, collinear overlap), by
// the textbook orientation test. `margin` receives the smallest |orientation| of the four, scaled
// to a length: when it is tiny the answer is decided by rounding and a caller may skip the case.
inline bool naive_segments_intersect(Vec a, Vec b, Vec c, Vec d, double* margin = nullptr) {
  auto orient = [](Vec p, Vec q, Vec r) { return cross(q - p, r - p); };
  auto on_segment = [](Vec p, Vec q, Vec r) {  // r collinear with [p, q]: inside its box?
    return std::min(p.x, q.x) <= r.x && r.x <= std::max(p.x, q.x) && std::min(p.y, q.y) <= r.y &&
           r.y <= std::max(p.y, q.y);
  };
  const double o1 = orient(a, b, c), o2 = orient(a, b, d), o3 = orient(c, d, a),
               o4 = orient(c, d, b);
  if (margin) {  // distances of the ends of each segment to the other's line (degenerate: point)
    const double lab = norm(b - a), lcd = norm(d - c);
    double m = INFINITY;
    if (lab > 0) m = std::min({m, std::abs(o1) / lab, std::abs(o2) / lab});
    if (lcd > 0) m = std::min({m, std::abs(o3) / lcd, std::abs(o4) / lcd});
    if (!(lab > 0) && !(lcd > 0)) m = norm(c - a);
    *margin = m;
  }
  if (((o1 > 0 && o2 < 0) || (o1 < 0 && o2 > 0)) && ((o3 > 0 && o4 < 0) || (o3 < 0 && o4 > 0)))
    return true;
  if (o1 == 0 && on_segment(a, b, c)) return true;
  if (o2 == 0 && on_segment(a, b, d)) return true;
  if (o3 == 0 && on_segment(c, d, a)) return true;
  if (o4 == 0 && on_segment(c, d, b)) return true;
  return false;
}

// The two spines of a SpinePair as segments, with r_j at the origin.
struct Segments {
  Vec ci, ui, cj, uj;  // centres and unit directions
  double Ai, Aj;
  Vec pi(double s) const { return ci + s * ui; }
  Vec pj(double t) const { return cj + t * uj; }
};
inline Segments segments_of(const SpinePair& p) {
  return {{p.dx, p.dy}, {p.uix, p.uiy}, {0, 0}, {p.ujx, p.ujy}, p.Ai, p.Aj};
}

inline bool naive_crossed(const SpinePair& p, double* margin = nullptr) {
  const Segments g = segments_of(p);
  return naive_segments_intersect(g.pi(-g.Ai), g.pi(g.Ai), g.pj(-g.Aj), g.pj(g.Aj), margin);
}

// Distance from the point s of spine i to spine j (exact projection, own implementation).
inline double naive_dist_to_j(const Segments& g, double s, double& t) {
  double lambda;
  const double r = naive_point_segment(g.pi(s), g.pj(-g.Aj), g.pj(g.Aj), lambda);
  t = -g.Aj + 2 * g.Aj * lambda;
  return r;
}

struct NaiveClosest {
  double r, s, t;
};
// Shortest spine-spine distance by golden-section minimisation over s of the distance from
// P_i(s) to spine j. That distance is a convex function of s (distance from a point moving on a
// line to a convex set), so the search finds the global minimum; 200 iterations shrink the
// bracket to 2 A_i 0.618^200 (below rounding). The endpoints are tried explicitly as well.
inline NaiveClosest naive_closest(const SpinePair& p) {
  const Segments g = segments_of(p);
  auto f = [&](double s) {
    double t;
    return naive_dist_to_j(g, s, t);
  };
  double a = -g.Ai, b = g.Ai;
  const double gr = 0.5 * (std::sqrt(5.0) - 1.0);
  double c = b - gr * (b - a), d = a + gr * (b - a);
  double fc = f(c), fd = f(d);
  for (int it = 0; it < 200 && b - a > 0; ++it) {
    if (fc < fd) {
      b = d, d = c, fd = fc;
      c = b - gr * (b - a), fc = f(c);
    } else {
      a = c, c = d, fc = fd;
      d = a + gr * (b - a), fd = f(d);
    }
  }
  NaiveClosest best{INFINITY, 0, 0};
  for (const double s : {0.5 * (a + b), -g.Ai, g.Ai}) {
    double t;
    const double r = naive_dist_to_j(g, s, t);
    if (r < best.r) best = {r, s, t};
  }
  return best;
}

// The four endpoint-to-segment candidates (s, t, distance) of the 2D rule, own implementation.
struct Candidate {
  double r, s, t;
};
inline std::vector<Candidate> naive_candidates(const SpinePair& p) {
  const Segments g = segments_of(p);
  std::vector<Candidate> c;
  for (const double s : {g.Ai, -g.Ai}) {
    double t;
    const double r = naive_dist_to_j(g, s, t);
    c.push_back({r, s, t});
  }
  for (const double t : {g.Aj, -g.Aj}) {
    double lambda;
    const double r = naive_point_segment(g.pj(t), g.pi(-g.Ai), g.pi(g.Ai), lambda);
    c.push_back({r, -g.Ai + 2 * g.Ai * lambda, t});
  }
  return c;
}

// Distance from the end of one spine to the other spine: "end of i at s" or "end of j at t".
inline double naive_end_of_i_to_j(const SpinePair& p, double s) {
  const Segments g = segments_of(p);
  double t;
  return naive_dist_to_j(g, s, t);
}
inline double naive_end_of_j_to_i(const SpinePair& p, double t) {
  const Segments g = segments_of(p);
  double lambda;
  return naive_point_segment(g.pj(t), g.pi(-g.Ai), g.pi(g.Ai), lambda);
}

// --- Random spine pairs ----------------------------------------------------------------------

inline SpinePair make_pair(double dx, double dy, double thi, double thj, double Ai, double Aj) {
  return {dx, dy, std::cos(thi), std::sin(thi), std::cos(thj), std::sin(thj), Ai, Aj};
}

// A random pair of spines, drawn from a mixture that puts many pairs in every geometry: generic
// (random offsets and angles), nearly parallel side by side, nearly aligned end to end, and
// near-crossing. Ai, Aj are drawn in [0, Amax] with a few exact zeros (disks).
inline SpinePair random_spine_pair(Rng& rng, double Amax = 2.0, double range = 3.0) {
  const double Ai = rng.chance(0.05) ? 0.0 : rng.uniform(0.0, Amax);
  const double Aj = rng.chance(0.05) ? 0.0 : rng.uniform(0.0, Amax);
  const double thi = rng.uniform(-kPi, kPi);
  const double kind = rng.uniform();
  if (kind < 0.4) {  // generic
    return make_pair(rng.uniform(-range, range), rng.uniform(-range, range), thi,
                     rng.uniform(-kPi, kPi), Ai, Aj);
  }
  const Vec ui{std::cos(thi), std::sin(thi)}, ni{-ui.y, ui.x};
  if (kind < 0.7) {  // nearly parallel (or antiparallel), side by side
    const double thj = thi + rng.uniform(-0.2, 0.2) + (rng.chance(0.5) ? kPi : 0.0);
    const double along = rng.uniform(-(Ai + Aj), Ai + Aj), across = rng.uniform(-1.3, 1.3);
    const Vec dvec = along * ui + across * ni;
    return make_pair(dvec.x, dvec.y, thi, thj, Ai, Aj);
  }
  if (kind < 0.85) {  // end to end
    const double thj = thi + rng.uniform(-1.5, 1.5);
    const double gap = rng.uniform(-0.3, 1.3);
    const Vec uj{std::cos(thj), std::sin(thj)};
    const double sign = rng.chance(0.5) ? 1.0 : -1.0;
    // Put the -end of j (or +end) a small gap beyond the +end of i, with a sideways offset.
    const Vec tip_i = Ai * ui;
    const Vec dir = (rng.uniform(-0.6, 0.6)) * ni + ui;
    const Vec tip_j = tip_i + (gap / norm(dir)) * dir;
    const Vec rj = tip_j + (sign * Aj) * uj;
    return make_pair(-rj.x, -rj.y, thi, thj, Ai, Aj);  // d = r_i - r_j with r_i = 0
  }
  // Near-crossing: tip of j near the side of i.
  const double thj = thi + rng.uniform(0.3, kPi - 0.3);
  const Vec uj{std::cos(thj), std::sin(thj)};
  const double s = rng.uniform(-Ai, Ai), gap = rng.uniform(-0.2, 1.0);
  const Vec tip_j = s * ui + gap * ni;
  const Vec rj = tip_j - Aj * uj;
  return make_pair(-rj.x, -rj.y, thi, thj, Ai, Aj);
}

// --- Random configurations ---------------------------------------------------------------------

// Independent nearest image under Lees-Edwards: the shortest of the images (dx + n L + m gamma L,
// dy + m L). Around the rounded m0 = round(dy/L) (|dy| <= L/2, so an image no longer than
// 0.71 L), any m two or more steps away has |dy| >= 1.5 L: m0 +- 1 suffices, and likewise n.
inline void naive_nearest_image(double L, double gamma, double& dx, double& dy) {
  double best = INFINITY, bx = dx, by = dy;
  const double m0 = std::round(dy / L);
  for (int m = -1; m <= 1; ++m) {
    const double mm = m - m0;
    const double ddy = dy + mm * L;
    const double sx = dx + mm * gamma * L;
    const double n0 = std::round(sx / L);
    for (int n = -1; n <= 1; ++n) {
      const double ddx = sx - (n0 + n) * L;
      const double q = ddx * ddx + ddy * ddy;
      if (q < best) best = q, bx = ddx, by = ddy;
    }
  }
  dx = bx, dy = by;
}

// Spines of particles i and j of c cross (nearest image), by the independent test.
inline bool naive_pair_crossed(const Configuration& c, std::size_t i, std::size_t j) {
  double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
  naive_nearest_image(c.box.L, c.box.gamma, dx, dy);
  const double reach = c.A[i] + c.A[j];
  if (dx * dx + dy * dy > (reach + 1e-9) * (reach + 1e-9)) return false;
  return naive_crossed({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]});
}

// Bidisperse configuration (make_bidisperse, size ratio 1.4) with random positions, orientations
// and strain coordinate; particles are placed one by one and a placement is retried while its
// spine crosses an already placed spine (as the initial state of a run does). Overlaps are allowed:
// at phi ~ 0.9 this gives many deep contacts of every type.
inline Configuration random_configuration(std::size_t N, double alpha, double phi, Rng& rng,
                                          bool avoid_crossing = true) {
  Configuration c = make_bidisperse(N, alpha, phi, 1.4);
  // Sizes in random order (make_bidisperse puts the small half first): particles next to each
  // other in memory then differ in size, so a kernel that mixes up records is caught.
  for (std::size_t i = N; i > 1; --i) {
    const std::size_t j = rng.index(i);
    std::swap(c.R[i - 1], c.R[j]);
    std::swap(c.A[i - 1], c.A[j]);
  }
  c.box.gamma = rng.gamma();
  const double L = c.box.L;
  for (std::size_t i = 0; i < N; ++i) {
    for (int attempt = 0;; ++attempt) {
      c.x[i] = rng.uniform(0.0, L);
      c.y[i] = rng.uniform(-0.5 * L, 0.5 * L);
      c.set_angle(i, rng.uniform(-kPi, kPi));
      bool ok = true;
      if (avoid_crossing && alpha > 0)
        for (std::size_t j = 0; j < i && ok; ++j) ok = !naive_pair_crossed(c, i, j);
      if (ok || attempt > 100000) break;
    }
  }
  return c;
}

// All pairs i < j (the kernels must give the same answer on any list that contains the touching
// pairs; the full list also exercises far-apart pairs and the nearest image at every distance).
inline void all_pairs(std::size_t n, std::vector<std::int32_t>& first,
                      std::vector<std::int32_t>& second) {
  first.clear(), second.clear();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      first.push_back(static_cast<std::int32_t>(i)), second.push_back(static_cast<std::int32_t>(j));
}

// Turns spine j parallel to spine i to within 1e-6 .. 1e-12 (either sign): both sides of the
// near-parallel (midpoint) rule.
inline void make_nearly_parallel(Rng& rng, SpinePair& p) {
  const double a = std::pow(10.0, -rng.uniform(6, 12)) * (rng.chance(0.5) ? 1 : -1);
  p.ujx = std::cos(a) * p.uix - std::sin(a) * p.uiy;
  p.ujy = std::sin(a) * p.uix + std::cos(a) * p.uiy;
}

// Axis-aligned spines at a separation on a 0.25 grid, half-lengths on a 0.5 grid: ties, zeros,
// points exactly on an axis.
inline SpinePair axis_grid_pair(Rng& rng) {
  static const double axes[4][2] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  const std::size_t ai = rng.index(4), aj = rng.index(4);
  SpinePair p;
  p.dx = 0.25 * double(int(rng.index(25)) - 12);
  p.dy = 0.25 * double(int(rng.index(25)) - 12);
  p.uix = axes[ai][0], p.uiy = axes[ai][1], p.ujx = axes[aj][0], p.ujy = axes[aj][1];
  p.Ai = 0.5 * double(rng.index(5));
  p.Aj = 0.5 * double(rng.index(5));
  return p;
}

}  // namespace sphero::test
