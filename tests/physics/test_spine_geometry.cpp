// Spine-spine geometry: shortest distance, closest points, crossing test and the overlap stretch.
// Hand-built edge cases with known answers, then thousands of random pairs against an independent
// minimisation (golden-section search, tests/support/random_configs.hpp) and an independent
// textbook segment-intersection test.
#include <gtest/gtest.h>

#include <cmath>

#include "random_configs.hpp"
#include "sphero/geometry/spine_geometry.hpp"

namespace sphero {
namespace {

using test::make_pair;

// P_i - P_j from (s, t), recomputed here.
void expect_consistent(const SpinePair& p, const ClosestPoints& c) {
  EXPECT_LE(std::abs(c.s), p.Ai);
  EXPECT_LE(std::abs(c.t), p.Aj);
  if (c.crossed) return;
  const double wx = p.dx + c.s * p.uix - c.t * p.ujx, wy = p.dy + c.s * p.uiy - c.t * p.ujy;
  EXPECT_NEAR(c.wx, wx, 1e-14);
  EXPECT_NEAR(c.wy, wy, 1e-14);
  EXPECT_NEAR(c.r, std::hypot(wx, wy), 1e-14);
}

// Naive four-endpoint distance (what the 2D rule returns when the crossing test is skipped).
double four_endpoint_distance(const SpinePair& p) {
  double m = INFINITY;
  for (const auto& c : test::naive_candidates(p)) m = std::min(m, c.r);
  return m;
}

TEST(SpineDistance, ParallelOverlappingProjections) {
  // i along x at the origin, j parallel at (0.5, -0.3): d = r_i - r_j = (-0.5, 0.3).
  for (const double thj : {0.0, kPi}) {  // parallel and antiparallel
    const SpinePair p = make_pair(-0.5, 0.3, 0.0, thj, 1.0, 1.0);
    const ClosestPoints c = closest_points(p);
    EXPECT_FALSE(c.crossed);
    EXPECT_NEAR(c.r, 0.3, 1e-15);
    EXPECT_NEAR(c.wx, 0.0, 1e-15);
    EXPECT_NEAR(c.wy, 0.3, 1e-15);  // from j towards i
    // Any point of the overlap [-0.5, 1] of spine i is a closest point.
    EXPECT_GE(c.s, -0.5 - 1e-15);
    EXPECT_LE(c.s, 1.0 + 1e-15);
    expect_consistent(p, c);
    const Stretch on_i = overlap_on_i(p), on_j = overlap_on_j(p);
    EXPECT_NEAR(on_i.lo, -0.5, 1e-15);
    EXPECT_NEAR(on_i.hi, 1.0, 1e-15);
    EXPECT_NEAR(on_i.end_distance_lo, 0.3, 1e-15);
    EXPECT_NEAR(on_i.end_distance_hi, 0.3, 1e-15);
    // On j (t measured along u_j): the part of j beside i is x in [0.5 - 1, 1]; in t that is
    // [-1, 0.5] when parallel and [-0.5, 1] when antiparallel.
    EXPECT_NEAR(on_j.lo, thj == 0.0 ? -1.0 : -0.5, 1e-15);
    EXPECT_NEAR(on_j.hi, thj == 0.0 ? 0.5 : 1.0, 1e-15);
    EXPECT_FALSE(on_j.empty());
  }
}

TEST(SpineDistance, ParallelNonOverlappingProjections) {
  // j parallel at (3, -0.3): i covers x in [-1, 1], j covers [2, 4].
  const SpinePair p = make_pair(-3.0, 0.3, 0.0, 0.0, 1.0, 1.0);
  const ClosestPoints c = closest_points(p);
  EXPECT_FALSE(c.crossed);
  EXPECT_NEAR(c.r, std::hypot(1.0, 0.3), 1e-15);
  EXPECT_DOUBLE_EQ(c.s, 1.0);
  EXPECT_DOUBLE_EQ(c.t, -1.0);
  EXPECT_TRUE(overlap_on_i(p).empty());
  EXPECT_TRUE(overlap_on_j(p).empty());
}

TEST(SpineDistance, CollinearSeparatedTouchingOverlapping) {
  // Axis-aligned and oblique lines; j's centre at distance `off` along the common line.
  for (const double th : {0.0, 0.3, 0.7, 1.1, 2.5, -2.0}) {
    const double ux = std::cos(th), uy = std::sin(th);
    // Separated: gap 0.5 between the ends.
    {
      const double off = 2.5;
      const SpinePair p{-off * ux, -off * uy, ux, uy, ux, uy, 1.0, 1.0};
      const ClosestPoints c = closest_points(p);
      EXPECT_FALSE(c.crossed) << th;
      EXPECT_NEAR(c.r, 0.5, 1e-15) << th;
      EXPECT_DOUBLE_EQ(c.s, 1.0);
      EXPECT_DOUBLE_EQ(c.t, -1.0);
    }
    // Touching ends (r = 0) and overlapping: crossed.
    for (const double off : {2.0, 1.7, 1.0, 0.3, 0.0, -1.3}) {
      const SpinePair p{-off * ux, -off * uy, ux, uy, ux, uy, 1.0, 1.0};
      const ClosestPoints c = closest_points(p);
      EXPECT_TRUE(c.crossed) << "theta=" << th << " offset=" << off << " r=" << c.r;
    }
  }
}

// Collinear overlaps at generic positions and orientations, where rounding leaves the
// four-candidate distance at ~1e-16 rather than exactly 0: still crossed, not a contact with a
// normal of arbitrary direction.
TEST(SpineDistance, CollinearOverlapAtGenericPositionsIsCrossed) {
  test::Rng rng(21);
  for (int k = 0; k < 20000; ++k) {
    const double th = rng.uniform(-kPi, kPi), ux = std::cos(th), uy = std::sin(th);
    const double Ai = rng.uniform(0.5, 2), Aj = rng.uniform(0.5, 2);
    const double off = rng.uniform(-0.99, 0.99) * (Ai + Aj);
    const double xi = rng.uniform(-20, 20), yi = rng.uniform(-20, 20);
    const double xj = xi + off * ux, yj = yi + off * uy;
    const double sign = rng.chance(0.5) ? 1.0 : -1.0;  // parallel or antiparallel
    const SpinePair p{xi - xj, yi - yj, ux, uy, sign * ux, sign * uy, Ai, Aj};
    const ClosestPoints c = closest_points(p);
    ASSERT_TRUE(c.crossed) << "k=" << k << " r=" << c.r << " offset=" << off;
  }
}

TEST(SpineDistance, TouchingEndsLShape) {
  // End (1, 0) of i touches end (1, 0) of j, j pointing up (u_j exactly (0, 1)): r = 0 exactly.
  const SpinePair p{-1.0, -1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0};  // r_j = (1, 1)
  const ClosestPoints c = closest_points(p);
  EXPECT_TRUE(c.crossed);
  EXPECT_EQ(c.r, 0.0);
  // The same with u_j = (cos(pi/2), sin(pi/2)) = (6e-17, 1): rounding leaves r ~ 1e-16, and the
  // ends still touch.
  EXPECT_TRUE(closest_points(make_pair(-1.0, -1.0, 0.0, kPi / 2, 1.0, 1.0)).crossed);
  // A small gap: r = gap between the ends.
  const SpinePair q = make_pair(-1.25, -1.0, 0.0, kPi / 2, 1.0, 1.0);  // r_j = (1.25, 1)
  const ClosestPoints cq = closest_points(q);
  EXPECT_FALSE(cq.crossed);
  EXPECT_NEAR(cq.r, 0.25, 1e-15);
  EXPECT_DOUBLE_EQ(cq.s, 1.0);
  EXPECT_DOUBLE_EQ(cq.t, -1.0);
}

TEST(SpineDistance, TShaped) {
  // j vertical, its upper tip at (0.3, -gap) below the side of i (along x, A_i = 1).
  const double Aj = 0.75;
  for (const double gap : {0.0, 1e-12, 1e-6, 0.01, 0.2}) {
    const SpinePair p{-0.3, Aj + gap, 1.0, 0.0, 0.0, 1.0, 1.0, Aj};  // r_j = (0.3, -Aj - gap)
    const ClosestPoints c = closest_points(p);
    if (gap == 0.0) {
      EXPECT_TRUE(c.crossed);
      EXPECT_EQ(c.r, 0.0);
      continue;
    }
    if (gap < 1e-10) {
      // Within the crossing tolerance (~1e-12 of the length scale): counted as touching spines.
      EXPECT_TRUE(c.crossed) << gap;
      continue;
    }
    EXPECT_FALSE(c.crossed) << gap;
    EXPECT_NEAR(c.r, gap, 1e-15);
    EXPECT_NEAR(c.s, 0.3, 1e-15);
    EXPECT_DOUBLE_EQ(c.t, Aj);
    EXPECT_NEAR(c.wx, 0.0, 1e-15);
    EXPECT_NEAR(c.wy, gap, 1e-15);
  }
  // The tip a little through the side: a T-shaped crossing.
  const SpinePair through{-0.3, Aj - 0.01, 1.0, 0.0, 0.0, 1.0, 1.0, Aj};
  EXPECT_TRUE(closest_points(through).crossed);
  // Oblique T: tip of j exactly on the side of i at a generic orientation (rounding leaves
  // r ~ 1e-16): still crossed.
  test::Rng rng(22);
  for (int k = 0; k < 2000; ++k) {
    const double thi = rng.uniform(-kPi, kPi), thj = thi + rng.uniform(0.3, kPi - 0.3);
    const double s = rng.uniform(-0.9, 0.9);
    const test::Vec ri{rng.uniform(-10, 10), rng.uniform(-10, 10)};
    const test::Vec ui{std::cos(thi), std::sin(thi)}, uj{std::cos(thj), std::sin(thj)};
    const test::Vec tip = ri + s * ui;
    const test::Vec rj = tip - Aj * uj;
    const SpinePair q{ri.x - rj.x, ri.y - rj.y, ui.x, ui.y, uj.x, uj.y, 1.0, Aj};
    ASSERT_TRUE(closest_points(q).crossed) << k << " r=" << closest_points(q).r;
  }
}

TEST(SpineDistance, XShapedCrossing) {
  // Perpendicular spines through the same centre.
  const SpinePair p = make_pair(0.0, 0.0, 0.0, kPi / 2, 1.0, 1.0);
  EXPECT_NEAR(four_endpoint_distance(p), 1.0, 1e-15);  // the spurious answer of the naive rule
  const ClosestPoints c = closest_points(p);
  EXPECT_TRUE(c.crossed);
  EXPECT_EQ(c.r, 0.0);
  // Generic X: crossing point inside both spines, at random angles.
  test::Rng rng(23);
  for (int k = 0; k < 2000; ++k) {
    const double thi = rng.uniform(-kPi, kPi), thj = thi + rng.uniform(0.05, kPi - 0.05);
    const double Ai = rng.uniform(0.2, 2), Aj = rng.uniform(0.2, 2);
    const double s = rng.uniform(-0.95, 0.95) * Ai, t = rng.uniform(-0.95, 0.95) * Aj;
    // Crossing point X = r_i + s u_i = r_j + t u_j, r_j = 0.
    const SpinePair q = make_pair(t * std::cos(thj) - s * std::cos(thi),
                                  t * std::sin(thj) - s * std::sin(thi), thi, thj, Ai, Aj);
    ASSERT_TRUE(closest_points(q).crossed) << k;
    EXPECT_GT(four_endpoint_distance(q), 0.0);
  }
}

TEST(SpineDistance, DisksArePoints) {
  // alpha = 0: both spines are points: r = |d|, s = t = 0.
  const SpinePair p = make_pair(0.3, -0.4, 0.7, -1.2, 0.0, 0.0);
  const ClosestPoints c = closest_points(p);
  EXPECT_FALSE(c.crossed);
  EXPECT_NEAR(c.r, 0.5, 1e-15);
  EXPECT_EQ(c.s, 0.0);
  EXPECT_EQ(c.t, 0.0);
  EXPECT_NEAR(c.wx, 0.3, 1e-16);
  EXPECT_NEAR(c.wy, -0.4, 1e-16);
  EXPECT_TRUE(overlap_on_i(p).empty());
  // A point beside a rod: distance to the segment.
  const SpinePair q = make_pair(0.5, 0.6, 0.0, 0.0, 0.0, 1.0);  // i a point at (0.5, 0.6)
  const ClosestPoints cq = closest_points(q);
  EXPECT_NEAR(cq.r, 0.6, 1e-15);
  EXPECT_NEAR(cq.t, 0.5, 1e-15);
  const SpinePair far = make_pair(1.5, 0.4, 0.0, 0.0, 0.0, 1.0);  // beyond the end of j
  EXPECT_NEAR(closest_points(far).r, std::hypot(0.5, 0.4), 1e-15);
  EXPECT_EQ(closest_points(far).t, 1.0);
  // Coincident disks: r = 0 is a crossing.
  EXPECT_TRUE(closest_points(make_pair(0, 0, 0, 0, 0, 0)).crossed);
}

TEST(SpineDistance, PointSegmentDistance) {
  double t;
  EXPECT_NEAR(point_segment_distance(0.3, 0.4, 1.0, 0.0, 1.0, t), 0.4, 1e-16);
  EXPECT_NEAR(t, 0.3, 1e-16);
  EXPECT_NEAR(point_segment_distance(2.0, 0.0, 1.0, 0.0, 1.0, t), 1.0, 1e-16);
  EXPECT_EQ(t, 1.0);
  EXPECT_NEAR(point_segment_distance(0.0, -3.0, 0.0, 1.0, 1.0, t), 2.0, 1e-16);
  EXPECT_EQ(t, -1.0);
}

// Brute force: random pairs of every geometry against the golden-section minimisation and the
// textbook intersection test.
TEST(SpineDistance, RandomPairsAgainstIndependentMinimisation) {
  test::Rng rng(24);
  int crossed = 0, apart = 0, ambiguous = 0, points_compared = 0;
  const int n = 6000;
  for (int k = 0; k < n; ++k) {
    const SpinePair p = test::random_spine_pair(rng);
    const ClosestPoints c = closest_points(p);
    expect_consistent(p, c);
    double margin;
    const bool ref_cross = test::naive_crossed(p, &margin);
    // Orientation determinants within 1e-9 of zero: the textbook test and the code may decide a
    // touching configuration differently by rounding; those are the exact-touching cases covered
    // above, so skip them here.
    if (margin < 1e-9) {
      ++ambiguous;
      continue;
    }
    ASSERT_EQ(c.crossed, ref_cross) << "k=" << k << " r=" << c.r;
    const test::NaiveClosest ref = test::naive_closest(p);
    if (ref_cross) {
      ++crossed;
      EXPECT_EQ(c.r, 0.0);
      EXPECT_LT(ref.r, 1e-9);  // the minimiser finds the intersection
      continue;
    }
    ++apart;
    // The minimum over s of a convex function found by golden-section search: accurate to
    // ~sqrt(eps) in s where the minimum is interior, but the value only to ~eps; 1e-10 allows for
    // the rounding of |P_i - P_j| at lengths ~ 5.
    EXPECT_NEAR(c.r, ref.r, 1e-10) << "k=" << k;
    EXPECT_GE(c.r, ref.r - 1e-10);  // nothing can beat the true minimum
    // The closest points themselves, where they are unique and well conditioned: spines far from
    // parallel (|sin| > 0.05). The s of an interior minimum is located to ~1e-8 by the search
    // (the distance is quadratic there), so 1e-6.
    const double sin_ij = p.uix * p.ujy - p.uiy * p.ujx;
    if (std::abs(sin_ij) > 0.05 && p.Ai > 0 && p.Aj > 0) {
      ++points_compared;
      EXPECT_NEAR(c.s, ref.s, 1e-6) << "k=" << k;
      EXPECT_NEAR(c.t, ref.t, 1e-6) << "k=" << k;
    }
    // Swapping i and j gives the same distance and swaps the points.
    const ClosestPoints cs = closest_points(swapped(p));
    EXPECT_FALSE(cs.crossed);
    EXPECT_NEAR(cs.r, c.r, 1e-14);
    if (std::abs(sin_ij) > 0.05) {
      EXPECT_NEAR(cs.s, c.t, 1e-12);
      EXPECT_NEAR(cs.t, c.s, 1e-12);
    }
  }
  // The mixture really exercises both outcomes; almost nothing is skipped.
  EXPECT_GT(crossed, n / 20);
  EXPECT_GT(apart, n / 2);
  EXPECT_GT(points_compared, n / 4);
  EXPECT_LT(ambiguous, n / 100);
}

// Dense sampling: no pair of sample points on the two spines is closer than r (to rounding), and
// the closest sample pair comes within the sampling resolution of r.
// The branch-free SpineApproach (the pair law's and the neighbour list's) against the same
// independent minimisation and crossing test, and against closest_points: the same crossing
// decision away from exact touching, the distance to rounding, w = P_i - P_j from its s and t.
TEST(SpineApproach, RandomPairsAgainstIndependentMinimisationAndClosestPoints) {
  test::Rng rng(25);
  int crossed = 0, apart = 0;
  for (int k = 0; k < 6000; ++k) {
    const SpinePair p = test::random_spine_pair(rng);
    SpineApproach a;
    a.find(p);
    double margin;
    const bool ref_cross = test::naive_crossed(p, &margin);
    if (margin < 1e-9) continue;  // touching to rounding: either decision is right
    ASSERT_EQ(a.crossed, ref_cross) << "k=" << k;
    ASSERT_EQ(a.crossed, closest_points(p).crossed) << "k=" << k;
    if (a.crossed) {
      ++crossed;
      continue;
    }
    ++apart;
    const test::NaiveClosest ref = test::naive_closest(p);
    EXPECT_NEAR(a.r, ref.r, 1e-10) << "k=" << k;
    EXPECT_NEAR(a.r, closest_points(p).r, 1e-13) << "k=" << k;
    EXPECT_LE(std::abs(a.s), p.Ai);
    EXPECT_LE(std::abs(a.t), p.Aj);
    EXPECT_NEAR(a.wx, p.dx + a.s * p.uix - a.t * p.ujx, 1e-13) << "k=" << k;
    EXPECT_NEAR(a.wy, p.dy + a.s * p.uiy - a.t * p.ujy, 1e-13) << "k=" << k;
    EXPECT_NEAR(a.r, std::hypot(a.wx, a.wy), 1e-13) << "k=" << k;
  }
  EXPECT_GT(crossed, 300);
  EXPECT_GT(apart, 3000);
}

TEST(SpineDistance, DenseSamplingBoundsTheDistance) {
  test::Rng rng(25);
  for (int k = 0; k < 200; ++k) {
    const SpinePair p = test::random_spine_pair(rng);
    const ClosestPoints c = closest_points(p);
    if (c.crossed) continue;
    const test::Segments g = test::segments_of(p);
    const int m = 200;
    double best = INFINITY;
    for (int a = 0; a <= m; ++a)
      for (int b = 0; b <= m; ++b) {
        const double s = p.Ai * (2.0 * a / m - 1), t = p.Aj * (2.0 * b / m - 1);
        best = std::min(best, test::norm(g.pi(s) - g.pj(t)));
      }
    EXPECT_GE(best, c.r - 1e-12);
    // Sample spacing 2A/m on each spine: the closest samples lie within (Ai + Aj)/m of the true
    // closest points.
    EXPECT_LE(best, c.r + (p.Ai + p.Aj) / m + 1e-12) << k;
  }
}

// The overlap stretch against its definition: the projection of the ends of j onto i's axis,
// clipped to [-A_i, A_i]; each end's distance is that of the corresponding spine end (an end of i
// where clipped, else the end of j) to the other spine.
TEST(OverlapStretch, RandomPairsAgainstDefinition) {
  test::Rng rng(26);
  int nonempty = 0;
  for (int k = 0; k < 5000; ++k) {
    const SpinePair p = test::random_spine_pair(rng);
    for (const bool from_j : {false, true}) {
      const SpinePair q = from_j ? swapped(p) : p;  // overlap_on_j(p) == overlap_on_i(swapped(p))
      const Stretch st = from_j ? overlap_on_j(p) : overlap_on_i(p);
      // Ends of j relative to r_i, projected on u_i.
      const double proj_plus =
          -(q.dx * q.uix + q.dy * q.uiy) + q.Aj * (q.ujx * q.uix + q.ujy * q.uiy);
      const double proj_minus =
          -(q.dx * q.uix + q.dy * q.uiy) - q.Aj * (q.ujx * q.uix + q.ujy * q.uiy);
      const double t_lo = proj_plus < proj_minus ? q.Aj : -q.Aj;  // end of j projecting lowest
      const double lo_raw = std::min(proj_plus, proj_minus),
                   hi_raw = std::max(proj_plus, proj_minus);
      const double lo = std::max(lo_raw, -q.Ai), hi = std::min(hi_raw, q.Ai);
      EXPECT_NEAR(st.lo, lo, 1e-13);
      EXPECT_NEAR(st.hi, hi, 1e-13);
      // Away from the clipping switch (a spine end projecting onto the other's end), the end
      // distances follow the definition.
      if (std::abs(lo_raw + q.Ai) > 1e-9 && std::abs(hi_raw - q.Ai) > 1e-9 &&
          std::abs(proj_plus - proj_minus) > 1e-9) {
        const double dlo = lo_raw <= -q.Ai ? test::naive_end_of_i_to_j(q, -q.Ai)
                                           : test::naive_end_of_j_to_i(q, t_lo);
        const double dhi = hi_raw >= q.Ai ? test::naive_end_of_i_to_j(q, q.Ai)
                                          : test::naive_end_of_j_to_i(q, -t_lo);
        EXPECT_NEAR(st.end_distance_lo, dlo, 1e-12) << k;
        EXPECT_NEAR(st.end_distance_hi, dhi, 1e-12) << k;
      }
      if (!st.empty()) ++nonempty;
      EXPECT_EQ(st.empty(), !(lo < hi));
    }
  }
  EXPECT_GT(nonempty, 2000);
}

}  // namespace
}  // namespace sphero
