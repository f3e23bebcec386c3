// Cell list + Verlet list under Lees-Edwards shear: the list equals the brute-force pair set at
// many strains (across wraps of gamma, with unwrapped predictor positions), its order is
// deterministic, it contains every touching pair, small boxes are refused or fall back to brute
// force, and the rebuild criterion is safe (a list it accepts still contains every touching pair).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <utility>
#include <vector>

#include "random_configs.hpp"
#include "sphero/core/error.hpp"
#include "sphero/forces/contact.hpp"
#include "sphero/geometry/neighbor_list.hpp"

namespace sphero {
namespace {

using PairSet = std::set<std::pair<std::int32_t, std::int32_t>>;

PairSet as_set(const std::vector<std::int32_t>& a, const std::vector<std::int32_t>& b) {
  PairSet s;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_LT(a[k], b[k]);  // stored with i < j
    s.insert({a[k], b[k]});
  }
  EXPECT_EQ(s.size(), a.size()) << "duplicate pairs";
  return s;
}

PairSet brute(const Configuration& c, double skin) {
  std::vector<std::int32_t> a, b;
  brute_force_pairs(c, skin, a, b);
  return as_set(a, b);
}

// Touching (or crossed) pairs by brute force over all pairs with the contact law.
PairSet touching(const Configuration& c) {
  PairSet s;
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
      test::naive_nearest_image(c.box.L, c.box.gamma, dx, dy);
      const double reach = c.A[i] + c.A[j] + c.R[i] + c.R[j];  // centres further apart: apart
      if (dx * dx + dy * dy >= reach * reach) continue;
      Contact ct;
      if (evaluate_contact({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}, c.R[i],
                           c.R[j], ct) != ContactStatus::Apart)
        s.insert({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j)});
    }
  return s;
}

bool contains(const PairSet& big, const PairSet& small) {
  return std::includes(big.begin(), big.end(), small.begin(), small.end());
}

// Independent check of the pair set: spine distance below d + skin, by the naive geometry.
PairSet naive_within(const Configuration& c, double skin) {
  PairSet s;
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
      test::naive_nearest_image(c.box.L, c.box.gamma, dx, dy);
      const double reach = c.A[i] + c.A[j] + c.R[i] + c.R[j] + skin + 1e-6;
      if (dx * dx + dy * dy >= reach * reach) continue;
      const SpinePair p{dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]};
      if (test::naive_crossed(p) || test::naive_closest(p).r < c.R[i] + c.R[j] + skin)
        s.insert({static_cast<std::int32_t>(i), static_cast<std::int32_t>(j)});
    }
  return s;
}

TEST(NeighborList, BruteForcePairsMatchIndependentGeometry) {
  for (const double alpha : {0.0, 1.0, 4.0}) {
    test::Rng rng(201);
    const Configuration c = test::random_configuration(96, alpha, 0.85, rng, false);
    const PairSet b = brute(c, 0.3), n = naive_within(c, 0.3);
    // Pairs within 1e-9 of the cut-off may be decided differently by rounding: compare the
    // symmetric difference after removing those.
    PairSet diff;
    std::set_symmetric_difference(b.begin(), b.end(), n.begin(), n.end(),
                                  std::inserter(diff, diff.begin()));
    for (const auto& [i, j] : diff) {
      double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
      test::naive_nearest_image(c.box.L, c.box.gamma, dx, dy);
      const double r =
          test::naive_closest({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}).r;
      EXPECT_NEAR(r, c.R[i] + c.R[j] + 0.3, 1e-9) << "pair " << i << "," << j;
    }
    EXPECT_GT(b.size(), 96u);
  }
}

// A configuration sheared affinely by dgamma: x += dgamma * y, gamma advanced (wrapping in
// (-1/2, 1/2]), positions wrapped.
void shear(Configuration& c, double dgamma) {
  for (std::size_t i = 0; i < c.size(); ++i) c.x[i] += dgamma * c.y[i];
  c.box.advance_strain(dgamma);
  c.wrap_all();
}

TEST(NeighborList, EqualsBruteForceAtManyStrains) {
  for (const double alpha : {0.0, 0.01, 1.0, 4.0}) {
    test::Rng rng(202 + static_cast<std::uint64_t>(alpha * 10));
    Configuration c = test::random_configuration(256, alpha, 0.85, rng);
    NeighborList nl(0.3);
    ASSERT_GE(std::floor(c.box.L / (2 * c.max_reach() + 0.3)), 3.0) << "cell path not exercised";
    double strain = 0;
    int wraps = 0;
    for (int step = 0; step < 24; ++step) {
      const double before = c.box.gamma;
      shear(c, 0.11);  // 24 x 0.11: gamma wraps twice or more
      strain += 0.11;
      if (c.box.gamma < before) ++wraps;
      // Random non-affine jiggle and turns, so the pair set changes from step to step.
      for (std::size_t i = 0; i < c.size(); ++i) {
        c.x[i] += rng.uniform(-0.2, 0.2), c.y[i] += rng.uniform(-0.2, 0.2);
        c.set_angle(i, c.theta[i] + rng.uniform(-0.2, 0.2));
      }
      c.wrap_all();
      nl.build(c, strain);
      const PairSet got = as_set(nl.first(), nl.second());
      ASSERT_EQ(got, brute(c, 0.3))
          << "alpha=" << alpha << " step " << step << " gamma=" << c.box.gamma;
      ASSERT_EQ(nl.size(), got.size())
          << "a pair listed twice; alpha=" << alpha << " step " << step;
      ASSERT_TRUE(contains(got, touching(c))) << "alpha=" << alpha << " step " << step;
      EXPECT_FALSE(nl.needs_rebuild(c, std::vector<double>(c.size(), 0.0),
                                    std::vector<double>(c.size(), 0.0), strain));
    }
    EXPECT_GE(wraps, 2);
    EXPECT_EQ(nl.builds(), 24);
  }
}

TEST(NeighborList, CellBinsHoldEachParticleInTheCellOfItsWrappedPosition) {
  // The binning the list build and cell_order share: each wrapped position lies in the box and
  // in the bounds of its cell, non-finite ones are taken as the origin, and the starts count each
  // cell's particles.
  test::Rng rng(207);
  Configuration c = test::random_configuration(500, 1.0, 0.85, rng);
  c.box.gamma = 0.31;
  for (std::size_t i = 0; i < c.size(); ++i) {  // unwrapped, as the predictor is
    const double m = rng.chance(0.3) ? (rng.chance(0.5) ? 1.0 : -1.0) : 0.0;
    c.y[i] += m * c.box.L, c.x[i] += m * c.box.gamma * c.box.L + (rng.chance(0.2) ? c.box.L : 0);
  }
  c.x[7] = std::numeric_limits<double>::quiet_NaN();
  c.y[9] = std::numeric_limits<double>::infinity();
  const NeighborList::Grid g = NeighborList::grid(c, 0.3);
  ASSERT_GE(g.cells, 3);
  NeighborList::CellBins b;
  NeighborList::bin_by_cell(c, g, b);
  const double L = c.box.L, cw = L / g.cells;
  std::vector<std::int32_t> count(std::size_t(g.cells) * g.cells, 0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    double x = c.x[i], y = c.y[i];
    if (i == 7 || i == 9) x = y = 0;
    c.box.wrap(x, y);
    EXPECT_EQ(b.wx[i], x) << i;
    EXPECT_EQ(b.wy[i], y) << i;
    ASSERT_TRUE(x >= 0 && x < L && y >= -0.5 * L && y < 0.5 * L) << i;
    const int row = b.cell[i] / g.cells, col = b.cell[i] % g.cells;
    EXPECT_TRUE(x >= col * cw - 1e-12 && x <= (col + 1) * cw + 1e-12) << i;
    EXPECT_TRUE(y + 0.5 * L >= row * cw - 1e-12 && y + 0.5 * L <= (row + 1) * cw + 1e-12) << i;
    ++count[std::size_t(b.cell[i])];
  }
  ASSERT_EQ(b.start.size(), count.size() + 1);
  EXPECT_EQ(b.start.front(), 0);
  for (std::size_t k = 0; k < count.size(); ++k) EXPECT_EQ(b.start[k + 1] - b.start[k], count[k]);
}

TEST(NeighborList, HandlesUnwrappedPositions) {
  // The Heun predictor is not wrapped: positions a little outside the central cell, and whole
  // boxes away, must give the same pairs.
  test::Rng rng(203);
  Configuration c = test::random_configuration(200, 1.0, 0.85, rng);
  c.box.gamma = 0.43;
  const PairSet want = brute(c, 0.3);
  Configuration u = c;
  for (std::size_t i = 0; i < u.size(); ++i) {
    const double m = rng.chance(0.3) ? (rng.chance(0.5) ? 1.0 : -1.0) : 0.0;
    u.y[i] += m * u.box.L;
    u.x[i] += m * u.box.gamma * u.box.L + (rng.chance(0.2) ? -u.box.L : 0.0);
  }
  NeighborList nl(0.3);
  nl.build(u, 0.0);
  EXPECT_EQ(as_set(nl.first(), nl.second()), want);
}

// The order the fast kernel relies on to hand out finished particles (ForcesDone): first
// nondecreasing, first < second, from the cell lists and from the brute-force search of small
// boxes alike; and each pair once (the second increasing among the pairs of a first: a pair
// listed twice would have its force added twice).
TEST(NeighborList, PairsComeByFirstParticleWithTheSecondAbove) {
  test::Rng rng(205);
  for (const std::size_t N : {std::size_t(30), std::size_t(400), std::size_t(3000)}) {
    for (const double alpha : {0.01, 4.0}) {
      const Configuration c = test::random_configuration(N, alpha, 0.85, rng);
      NeighborList nl(0.3);
      nl.build(c, 0.0);
      ASSERT_GT(nl.size(), N / 2);
      if (N == 30 && alpha == 4.0) {
        ASSERT_LT(NeighborList::grid(c, 0.3).cells, 3);  // the brute-force search
      }
      for (std::size_t k = 0; k < nl.size(); ++k) {
        ASSERT_LT(nl.first()[k], nl.second()[k]) << "N " << N << ", pair " << k;
        if (k > 0) {
          ASSERT_LE(nl.first()[k - 1], nl.first()[k]) << "N " << N << ", pair " << k;
          if (nl.first()[k - 1] == nl.first()[k]) {
            ASSERT_LT(nl.second()[k - 1], nl.second()[k]) << "N " << N << ", pair " << k;
          }
        }
      }
    }
  }
}

// merge: the two largest of a set from the two largest of its parts, split anywhere (as the
// integrator splits its motions into slabs), with repeats, zeros, infinities and NaN (counted as
// infinite), against top_two of the whole.
TEST(NeighborList, TopTwoOfPartsMergeToTheTopTwoOfTheWhole) {
  test::Rng rng(206);
  for (int trial = 0; trial < 400; ++trial) {
    const std::size_t n = rng.index(70);
    std::vector<double> m(n);
    for (double& v : m) {
      const std::size_t kind = rng.index(20);
      v = kind == 0   ? 0.0
          : kind == 1 ? INFINITY
          : kind == 2 ? NAN
          : kind < 6  ? 0.25
                      : rng.uniform();
    }
    const TopTwo whole = top_two(m.data(), n);
    TopTwo parts;
    for (std::size_t lo = 0; lo < n;) {
      const std::size_t hi = std::min(n, lo + 1 + rng.index(20));
      parts = merge(parts, top_two(m.data() + lo, hi - lo));
      lo = hi;
    }
    ASSERT_EQ(parts.m1, whole.m1) << "trial " << trial;
    ASSERT_EQ(parts.m2, whole.m2) << "trial " << trial;
  }
}

TEST(NeighborList, OrderIsDeterministic) {
  test::Rng rng(204);
  const Configuration c = test::random_configuration(256, 1.0, 0.85, rng);
  const Configuration other = test::random_configuration(300, 4.0, 0.8, rng);
  NeighborList a(0.3), b(0.3);
  a.build(c, 0.0);
  const auto first = a.first(), second = a.second();
  a.build(c, 0.0);  // twice on the same object
  EXPECT_EQ(a.first(), first);
  EXPECT_EQ(a.second(), second);
  b.build(other, 0.0);  // a used workspace from a different, larger system
  b.build(c, 0.0);
  EXPECT_EQ(b.first(), first);
  EXPECT_EQ(b.second(), second);
  // Restoring from the saved reference rebuilds the identical list, also after the particles
  // have moved on.
  Configuration moved = c;
  for (std::size_t i = 0; i < moved.size(); ++i) moved.x[i] += 0.05;
  NeighborList r(0.3);
  r.restore(moved, a.reference());
  EXPECT_EQ(r.first(), first);
  EXPECT_EQ(r.second(), second);
}

TEST(NeighborList, RefusesTooSmallBox) {
  // A few long rods: L below twice the interaction range.
  for (const std::size_t N : {2u, 4u, 8u}) {
    Configuration c = make_bidisperse(N, 4.0, 0.5, 1.4);
    for (std::size_t i = 0; i < N; ++i) c.x[i] = 0.1 * static_cast<double>(i);
    const double Lmin = NeighborList::min_box_length(c.max_reach(), 0.3);
    ASSERT_LT(c.box.L, Lmin) << N;
    NeighborList nl(0.3);
    EXPECT_THROW(nl.build(c, 0.0), Error) << N;
  }
  // Just below and just above the limit.
  Configuration c = make_bidisperse(8, 1.0, 0.5, 1.4);
  const double Lmin = NeighborList::min_box_length(c.max_reach(), 0.3);
  EXPECT_DOUBLE_EQ(Lmin, 2 * (2 * 1.4 + 0.3));
  c.box.L = Lmin * (1 - 1e-12);
  NeighborList nl(0.3);
  EXPECT_THROW(nl.build(c, 0.0), Error);
  c.box.L = Lmin;
  EXPECT_NO_THROW(nl.build(c, 0.0));
}

TEST(NeighborList, SmallAndBorderlineBoxesMatchBruteForce) {
  // L between 2 r_c and 3 r_c (fewer than 3 cells: brute force), just above 3 r_c (3 cells: each
  // row search wraps to every column and the rows above and below are the same two rows), and 4
  // r_c.
  test::Rng rng(205);
  for (const double alpha : {0.0, 1.0, 4.0}) {
    const double rc = 2 * 0.7 * (1 + alpha) + 0.3;
    for (const double cells : {2.0, 2.5, 2.999, 3.0001, 3.5, 4.2}) {
      Configuration c = make_bidisperse(24, alpha, 0.5, 1.4);
      c.box.L = cells * rc;
      for (int rep = 0; rep < 4; ++rep) {
        c.box.gamma = rng.gamma();
        for (std::size_t i = 0; i < c.size(); ++i) {
          c.x[i] = rng.uniform(0, c.box.L);
          c.y[i] = rng.uniform(-0.5, 0.5) * c.box.L;
          c.set_angle(i, rng.uniform(-kPi, kPi));
        }
        NeighborList nl(0.3);
        nl.build(c, 0.0);
        EXPECT_DOUBLE_EQ(nl.interaction_range(), rc);
        ASSERT_EQ(as_set(nl.first(), nl.second()), brute(c, 0.3))
            << "alpha=" << alpha << " L/rc=" << cells << " gamma=" << c.box.gamma;
      }
    }
  }
}

// --- Rebuild criterion --------------------------------------------------------------------------

TEST(NeighborList, NeedsRebuildUnderAffineShearAndNonAffineMotion) {
  test::Rng rng(206);
  const double skin = 0.3;
  for (const double alpha : {0.0, 1.0, 4.0}) {
    const Configuration c0 = test::random_configuration(256, alpha, 0.85, rng);
    NeighborList nl(skin);
    nl.build(c0, 5.0);
    const double rc = nl.interaction_range();
    EXPECT_DOUBLE_EQ(rc, 2 * c0.max_reach() + skin);
    const std::vector<double> zero(c0.size(), 0.0);
    EXPECT_FALSE(nl.needs_rebuild(c0, zero, zero, 5.0));  // right after the build
    // Pure affine shear: no rebuild while dgamma r_c < skin; the list then still contains every
    // touching pair.
    for (const double frac : {0.1, 0.5, 0.9, 0.999}) {
      const double dg = frac * skin / rc;
      Configuration c = c0;
      shear(c, dg);
      EXPECT_FALSE(nl.needs_rebuild(c, zero, zero, 5.0 + dg)) << frac;
      EXPECT_FALSE(nl.needs_rebuild(c, zero, zero, 5.0 - dg)) << frac;  // either direction
      EXPECT_TRUE(contains(as_set(nl.first(), nl.second()), touching(c))) << frac;
    }
    EXPECT_TRUE(nl.needs_rebuild(c0, zero, zero, 5.0 + 1.001 * skin / rc));
    // Non-affine displacement: two particles whose displacements sum past the skin.
    std::vector<double> dnx = zero, dny = zero;
    dnx[3] = 0.1, dny[3] = 0.0;
    dnx[77] = 0.0, dny[77] = -0.19;  // 0.29 < skin
    EXPECT_FALSE(nl.needs_rebuild(c0, dnx, dny, 5.0));
    dny[77] = -0.21;  // 0.31 > skin
    EXPECT_TRUE(nl.needs_rebuild(c0, dnx, dny, 5.0));
    // One particle alone past the skin.
    std::vector<double> one = zero;
    one[10] = 0.31;
    EXPECT_TRUE(nl.needs_rebuild(c0, one, zero, 5.0));
    // Many particles each moved by a little: only the two largest count.
    std::vector<double> many(c0.size(), 0.14);
    EXPECT_FALSE(nl.needs_rebuild(c0, many, zero, 5.0));
    many[5] = 0.17;
    EXPECT_TRUE(nl.needs_rebuild(c0, many, zero, 5.0));
    // A turn counts as the spine end's displacement A |u - u_build|.
    if (alpha > 0) {
      Configuration turned = c0;
      const double A = turned.A[20];
      const double ang = 2 * std::asin(0.31 / (2 * A));  // chord A |du| = 0.31
      turned.set_angle(20, turned.theta[20] + ang);
      EXPECT_TRUE(nl.needs_rebuild(turned, zero, zero, 5.0));
      turned = c0;
      turned.set_angle(20, turned.theta[20] + 2 * std::asin(0.29 / (2 * A)));
      EXPECT_FALSE(nl.needs_rebuild(turned, zero, zero, 5.0));
    }
  }
}

// Safety of the criterion: random non-affine displacements, turns and shear such that
// needs_rebuild says false; the old list must still contain every touching pair of the new
// configuration.
TEST(NeighborList, AcceptedListStillContainsEveryTouchingPair) {
  test::Rng rng(207);
  const double skin = 0.3;
  int accepted = 0;
  for (const double alpha : {0.0, 1.0, 4.0}) {
    const Configuration c0 = test::random_configuration(160, alpha, 0.85, rng);
    NeighborList nl(skin);
    nl.build(c0, 0.0);
    const PairSet list = as_set(nl.first(), nl.second());
    for (int trial = 0; trial < 12; ++trial) {
      Configuration c = c0;
      const double dg = rng.uniform(-1, 1) * 0.5 * skin / nl.interaction_range();
      const double amp = rng.uniform(0.0, 0.15);
      std::vector<double> dnx(c.size()), dny(c.size());
      for (std::size_t i = 0; i < c.size(); ++i) {
        dnx[i] = rng.uniform(-amp, amp), dny[i] = rng.uniform(-amp, amp);
        c.x[i] += dg * c.y[i] + dnx[i];
        c.y[i] += dny[i];
        c.set_angle(i, c.theta[i] + rng.uniform(-0.02, 0.02));
      }
      c.box.advance_strain(dg);
      c.wrap_all();
      if (nl.needs_rebuild(c, dnx, dny, dg)) continue;
      ++accepted;
      ASSERT_TRUE(contains(list, touching(c))) << "alpha=" << alpha << " trial " << trial;
      // Stronger: every pair within d of each other is in the list (the skin is not overrun).
      ASSERT_TRUE(contains(list, brute(c, 0.0)));
    }
  }
  EXPECT_GT(accepted, 10);
}

}  // namespace
}  // namespace sphero
