// The pair law written once: the scalar evaluation and the block path (lane arrays evaluated in
// a loop that vectorises) give the same bits for every geometry, including near-parallel rods on
// both sides of the midpoint threshold, spines within a few crossing tolerances of touching, end
// to end, axis-aligned ties and pairs across the Lees-Edwards boundary; and through
// compute_forces the fast kernel gives the reference kernel's bits pair by pair.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "random_configs.hpp"
#include "sphero/forces/contact.hpp"
#include "sphero/forces/force_field.hpp"
#include "sphero/forces/pair_lanes.hpp"
#include "sphero/forces/pair_law.hpp"

namespace sphero {
namespace {

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

struct Placed {
  double xi, yi, xj, yj;
  SpinePair p;  // directions and half-lengths (p.dx, p.dy: the wanted nearest image)
  double Ri, Rj;
};

// The spine pair with its tip of j put at distance `gap` from the side of i (gap of order of the
// crossing tolerance: both sides of r <= crossing_distance).
SpinePair near_touching(test::Rng& rng) {
  const double Ai = rng.uniform(0.2, 2.0), Aj = rng.uniform(0.2, 2.0);
  const double thi = rng.uniform(-kPi, kPi), thj = thi + rng.uniform(0.3, kPi - 0.3);
  const test::Vec ui{std::cos(thi), std::sin(thi)}, ni{-ui.y, ui.x};
  const test::Vec uj{std::cos(thj), std::sin(thj)};
  const double scale = 1.0 + 2 * (Ai + Aj);
  const double gap = kCrossingTolerance * scale * rng.uniform(-3.0, 3.0);
  const bool end_to_end = rng.chance(0.3);
  // End to end: the -end of j beyond the +end of i; else the tip of j on the side of i.
  const test::Vec tip_j = end_to_end ? (Ai + gap) * ui : rng.uniform(-Ai, Ai) * ui + gap * ni;
  const test::Vec rj = tip_j + (end_to_end ? Aj : -Aj) * (end_to_end ? ui : uj);
  if (end_to_end) return {-rj.x, -rj.y, ui.x, ui.y, ui.x, ui.y, Ai, Aj};
  return {-rj.x, -rj.y, ui.x, ui.y, uj.x, uj.y, Ai, Aj};
}

// Random pairs of every kind at random places of a sheared box (many across its boundaries).
std::vector<Placed> random_pairs(test::Rng& rng, std::size_t n, double L, double gamma) {
  std::vector<Placed> out;
  const Box box{L, gamma};
  for (std::size_t k = 0; k < n; ++k) {
    SpinePair p = test::random_spine_pair(rng);
    const double kind = rng.uniform();
    if (kind < 0.05) {  // exactly parallel
      p.ujx = p.uix, p.ujy = p.uiy;
    } else if (kind < 0.12) {  // parallel to 1e-6 .. 1e-12: both sides of the midpoint rule
      test::make_nearly_parallel(rng, p);
    } else if (kind < 0.25) {  // within a few crossing tolerances of touching
      p = near_touching(rng);
    } else if (kind < 0.35) {  // axis-aligned on a grid: ties and zeros
      p = test::axis_grid_pair(rng);
    }
    Placed q;
    q.p = p;
    q.xj = rng.uniform(0, L), q.yj = rng.uniform(-0.5, 0.5) * L;
    q.xi = q.xj + p.dx, q.yi = q.yj + p.dy;
    box.wrap(q.xi, q.yi);
    q.Ri = rng.chance(0.5) ? 0.5 : 0.7, q.Rj = rng.chance(0.5) ? 0.5 : 0.7;
    out.push_back(q);
  }
  return out;
}

TEST(PairLaw, ScalarAndBlockPathsGiveTheSameBitsForEveryGeometry) {
  test::Rng rng(2031);
  const double L = 30;
  long long touching = 0, crossed = 0, special = 0, lanes = 0, tolerance_crossed = 0, full = 0;
  for (int rep = 0; rep < 4; ++rep) {
    const double gamma = rng.gamma();
    const ImageFrame frame(Box{L, gamma});
    const std::vector<Placed> pairs = random_pairs(rng, 4000, L, gamma);
    for (std::size_t b = 0; b + kPairLanes <= pairs.size(); b += kPairLanes) {
      PairLanesIn in;
      for (int k = 0; k < kPairLanes; ++k) {
        const Placed& q = pairs[b + std::size_t(k)];
        in.xi[k] = q.xi, in.yi[k] = q.yi, in.uxi[k] = q.p.uix, in.uyi[k] = q.p.uiy;
        in.Ai[k] = q.p.Ai, in.Ri[k] = q.Ri;
        in.xj[k] = q.xj, in.yj[k] = q.yj, in.uxj[k] = q.p.ujx, in.uyj[k] = q.p.ujy;
        in.Aj[k] = q.p.Aj, in.Rj[k] = q.Rj;
      }
      PairLanesOut out;
      evaluate_lanes<true>(&in, &out, frame);
      for (int k = 0; k < kPairLanes; ++k) {
        const Placed& q = pairs[b + std::size_t(k)];
        double dx = q.xi - q.xj, dy = q.yi - q.yj;
        frame.nearest_image(dx, dy);
        PairLaw law({dx, dy, q.p.uix, q.p.uiy, q.p.ujx, q.p.ujy, q.p.Ai, q.p.Aj}, q.Ri, q.Rj);
        law.evaluate();
        const double flag =
            law.crossed ? kLaneCrossed : (law.near_parallel ? kLaneSpecial : kLaneOrdinary);
        ASSERT_TRUE(same_bits(out.dx[k], dx) && same_bits(out.dy[k], dy)) << b + k;
        ASSERT_EQ(out.flag[k], flag) << b + k;
        ASSERT_EQ(out.touch[k] != 0.0, law.touching) << b + k;
        EXPECT_TRUE(same_bits(out.r[k], law.r)) << b + k;
        EXPECT_TRUE(same_bits(out.rod[k], law.touching ? law.r / law.d : INFINITY)) << b + k;
        EXPECT_TRUE(same_bits(out.fx[k], law.fx)) << b + k;
        EXPECT_TRUE(same_bits(out.fy[k], law.fy)) << b + k;
        EXPECT_TRUE(same_bits(out.ti[k], law.torque_i)) << b + k;
        EXPECT_TRUE(same_bits(out.tj[k], law.torque_j)) << b + k;
        EXPECT_TRUE(same_bits(out.en[k], law.energy)) << b + k;
        // The full contact law (types, stretches, arms) has the same force where it does not
        // move the force points (the midpoint rule).
        Contact ct;
        const ContactStatus st = evaluate_contact(law.p, q.Ri, q.Rj, ct);
        // (The midpoint rule can find a near-parallel touching pair crossed at the midpoints.)
        const ContactStatus want = law.crossed    ? ContactStatus::Crossed
                                   : law.touching ? ContactStatus::Touching
                                                  : ContactStatus::Apart;
        if (!law.near_parallel) {
          ASSERT_EQ(st, want) << b + k;
        }
        if (st == ContactStatus::Touching && !ct.parallel_midpoint) {
          EXPECT_TRUE(same_bits(ct.fx, out.fx[k]) && same_bits(ct.fy, out.fy[k])) << b + k;
          EXPECT_TRUE(same_bits(ct.torque_i, out.ti[k]) && same_bits(ct.torque_j, out.tj[k]))
              << b + k;
          EXPECT_TRUE(same_bits(ct.r, out.r[k]) && same_bits(ct.energy, out.en[k])) << b + k;
          ++full;
        }
        // The image is the nearest one (the independent brute-force search).
        double nx = q.xi - q.xj, ny = q.yi - q.yj;
        test::naive_nearest_image(L, gamma, nx, ny);
        EXPECT_NEAR(dx, nx, 1e-12) << b + k;
        EXPECT_NEAR(dy, ny, 1e-12) << b + k;
        ++lanes;
        touching += law.touching;
        crossed += law.crossed;
        special += law.near_parallel;
        tolerance_crossed += law.crossed && law.r > 0 && law.r <= crossing_distance(law.p);
      }
      if (HasFatalFailure()) return;
    }
  }
  // Every branch was taken.
  EXPECT_GT(lanes, 15000);
  EXPECT_GT(touching, 3000);
  EXPECT_GT(crossed, 300);
  EXPECT_GT(special, 100);
  EXPECT_GT(tolerance_crossed, 100);
  EXPECT_GT(full, 2500);
}

// Each pair (2k, 2k+1) of the random geometries alone in a big box (no other pair touches), so
// that every particle's force and torque is one pair's: the fast kernel (blocks, AVX-512 gather
// and scatter where built with it, the midpoint rule by the full law) gives the reference
// kernel's bits for every pair, and the same sums.
TEST(PairLaw, FastKernelGivesTheBitsOfTheReferenceKernelPairByPair) {
  test::Rng rng(2032);
  long long contacts = 0, midpoint = 0, deep = 0;
  for (int rep = 0; rep < 3; ++rep) {
    const std::size_t n = 2000;
    const double L = 40.0 * std::ceil(std::sqrt(double(n)));  // one pair per 40 x 40 cell
    const double gamma = rng.gamma();
    std::vector<Placed> pairs = random_pairs(rng, n, 30, gamma);
    Configuration c;
    c.resize(2 * n);
    c.box.L = L;
    c.box.gamma = gamma;
    const std::size_t per_row = std::size_t(L / 40.0);
    std::vector<std::int32_t> first, second;
    for (std::size_t k = 0; k < n; ++k) {
      const Placed& q = pairs[k];
      // Cells of the big box; the last row straddles the Lees-Edwards boundary.
      const double cx = 40.0 * double(k % per_row), cy = 40.0 * double(k / per_row) - 0.5 * L;
      const std::size_t i = 2 * k, j = 2 * k + 1;
      c.x[j] = cx + 20.0, c.y[j] = cy + (k / per_row + 1 == per_row ? 39.9 : 20.0);
      c.x[i] = c.x[j] + q.p.dx, c.y[i] = c.y[j] + q.p.dy;
      c.box.wrap(c.x[i], c.y[i]);
      c.box.wrap(c.x[j], c.y[j]);
      c.ux[i] = q.p.uix, c.uy[i] = q.p.uiy, c.ux[j] = q.p.ujx, c.uy[j] = q.p.ujy;
      c.A[i] = q.p.Ai, c.A[j] = q.p.Aj, c.R[i] = q.Ri, c.R[j] = q.Rj;
      c.theta[i] = std::atan2(q.p.uiy, q.p.uix), c.theta[j] = std::atan2(q.p.ujy, q.p.ujx);
      double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
      c.box.nearest_image(dx, dy);
      Contact ct;
      const ContactStatus st = evaluate_contact(
          {dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}, c.R[i], c.R[j], ct);
      if (st == ContactStatus::Crossed) continue;  // compute_forces names only the first
      contacts += st == ContactStatus::Touching;
      midpoint += st == ContactStatus::Touching && ct.parallel_midpoint;
      first.push_back(std::int32_t(i));
      second.push_back(std::int32_t(j));
    }
    for (const Extras e : {Extras::No, Extras::Yes, Extras::Gaps}) {
      ForceResult ref, fast;
      compute_forces(c, first, second, KernelKind::Reference, e, ref);
      compute_forces(c, first, second, KernelKind::Fast, e, fast);
      ASSERT_FALSE(ref.crossed());
      ASSERT_FALSE(fast.crossed());
      for (std::size_t p = 0; p < c.size(); ++p) {
        ASSERT_TRUE(same_bits(ref.fx[p] + 0.0, fast.fx[p] + 0.0)) << p;
        ASSERT_TRUE(same_bits(ref.fy[p] + 0.0, fast.fy[p] + 0.0)) << p;
        ASSERT_TRUE(same_bits(ref.tau[p] + 0.0, fast.tau[p] + 0.0)) << p;
      }
      if (e == Extras::No) continue;
      EXPECT_TRUE(same_bits(ref.energy, fast.energy));
      EXPECT_TRUE(same_bits(ref.wxx, fast.wxx));
      EXPECT_TRUE(same_bits(ref.wxy, fast.wxy));
      EXPECT_TRUE(same_bits(ref.wyx, fast.wyx));
      EXPECT_TRUE(same_bits(ref.wyy, fast.wyy));
      EXPECT_EQ(ref.contacts, fast.contacts);
      EXPECT_EQ(ref.deep_contacts, fast.deep_contacts);
      if (e == Extras::Yes) deep += ref.deep_contacts;
      EXPECT_TRUE(same_bits(ref.min_r_over_d, fast.min_r_over_d));
      ASSERT_EQ(ref.min_gap.size(), e == Extras::Gaps ? c.size() : 0);
      ASSERT_EQ(fast.min_gap.size(), ref.min_gap.size());
      for (std::size_t p = 0; p < ref.min_gap.size(); ++p)
        ASSERT_TRUE(same_bits(ref.min_gap[p], fast.min_gap[p])) << p;
    }
  }
  EXPECT_GT(contacts, 1500);
  EXPECT_GT(midpoint, 30);
  EXPECT_GT(deep, 30);  // r < 0.05 d: the deep count and min r/d are compared where they matter
}

}  // namespace
}  // namespace sphero
