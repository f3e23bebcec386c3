// The particle order (geometry/particle_order.hpp) and the integrator's reordering:
// (a) cell_order is a stable sort by row-major cell; gather and in_user_labels undo each other;
// (b) wrapping leaves points inside the box as they are; the two largest motions are exact; the
//     fused step's list decisions and large rotations equal the plain ones;
// (c) reordering is invisible in the user's labels: the same particles (shapes) under the same
//     labels, on the trajectory of a run that never reorders (to rounding), and the start itself
//     bit for bit before the first step;
// (d) no measured quantity depends on labels (the sampler on a permuted copy of a state);
// (e) a run restored from its state just before a reorder continues bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iostream>
#include <limits>
#include <random>
#include <vector>

#include "relaxed_state.hpp"
#include "same_bits.hpp"
#include "sphero/core/error.hpp"
#include "sphero/dynamics/heun_integrator.hpp"
#include "sphero/geometry/neighbor_list.hpp"
#include "sphero/geometry/particle_order.hpp"
#include "sphero/measure/sampler.hpp"

namespace sphero {
namespace {

using test::same_bits;
using Reorder = IntegratorParams::Reorder;

bool same_bits(const Configuration& a, const Configuration& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.ux, b.ux) &&
         same_bits(a.uy, b.uy) && same_bits(a.theta, b.theta) && same_bits(a.R, b.R) &&
         same_bits(a.A, b.A) && a.box.L == b.box.L && a.box.gamma == b.box.gamma;
}
bool same_bits(const DynamicState& a, const DynamicState& b) {
  return same_bits(a.config, b.config) && a.strain == b.strain && a.step == b.step &&
         same_bits(a.dnx, b.dnx) && same_bits(a.dny, b.dny) &&
         same_bits(a.list_ref.x, b.list_ref.x) && same_bits(a.list_ref.uy, b.list_ref.uy) &&
         a.list_ref.builds == b.list_ref.builds && a.order == b.order;
}

// A dense relaxed state, large enough for a 3 x 3 (here 5 x 5 or more) cell grid.
Configuration dense(double alpha, double phi, std::size_t n, std::uint64_t seed) {
  return test::relaxed_configuration(alpha, phi, n, seed);
}

// --- (a) ---------------------------------------------------------------------------------------

TEST(CellOrder, IsAStableRowMajorSortByCell) {
  Configuration c = dense(1.0, 0.85, 300, 5);
  const NeighborList::Grid g = NeighborList::grid(c, 0.3);
  ASSERT_GE(g.cells, 3);
  // Unwrapped copies in other images must land in the same cells.
  c.x[7] += 3 * c.box.L;
  c.y[11] -= c.box.L, c.x[11] -= c.box.gamma * c.box.L;
  const std::vector<std::int32_t> perm = cell_order(c, 0.3);
  ASSERT_TRUE(is_permutation(perm, c.size()));
  const double cw = c.box.L / g.cells;
  auto cell = [&](std::size_t i) {
    double x = c.x[i], y = c.y[i];
    c.box.wrap(x, y);
    return int(std::floor((y + 0.5 * c.box.L) / cw)) * g.cells + int(std::floor(x / cw));
  };
  long long changes = 0;
  for (std::size_t k = 1; k < perm.size(); ++k) {
    const int a = cell(std::size_t(perm[k - 1])), b = cell(std::size_t(perm[k]));
    ASSERT_LE(a, b) << k;
    if (a == b) {
      EXPECT_LT(perm[k - 1], perm[k]) << "not stable at " << k;
    }
    changes += a != b;
  }
  EXPECT_GT(changes, g.cells * g.cells / 2);  // the particles do fill many cells
  // Sorting the sorted gives the identity.
  Configuration s = c;
  gather(s, perm);
  EXPECT_EQ(cell_order(s, 0.3), identity_order(c.size()));
  // A grid below 3 x 3: no order.
  const Configuration small = make_bidisperse(20, 1.0, 0.85, 1.4);
  ASSERT_LT(NeighborList::grid(small, 0.3).cells, 3);
  EXPECT_TRUE(cell_order(small, 0.3).empty());
}

TEST(CellOrder, GatherAndUserLabelsUndoEachOther) {
  const Configuration c = dense(0.5, 0.84, 200, 3);
  std::vector<std::int32_t> perm = identity_order(c.size());
  std::mt19937 rng(4);
  std::shuffle(perm.begin(), perm.end(), rng);
  Configuration p = c;
  gather(p, perm);
  for (std::size_t k = 0; k < c.size(); ++k) {
    EXPECT_EQ(p.x[k], c.x[std::size_t(perm[k])]);
    EXPECT_EQ(p.R[k], c.R[std::size_t(perm[k])]);
  }
  // An order gathered with the same permutation maps every internal index to its label.
  std::vector<std::int32_t> order = identity_order(c.size());
  gather(order, perm);
  EXPECT_EQ(order, perm);
  EXPECT_TRUE(same_bits(in_user_labels(p, order), c));
  EXPECT_FALSE(is_permutation({0, 2, 2}, 3));
  EXPECT_FALSE(is_permutation({0, 1, 3}, 3));
  EXPECT_FALSE(is_permutation({0, 1}, 3));
  EXPECT_TRUE(is_permutation({2, 0, 1}, 3));
}

// --- (b) ---------------------------------------------------------------------------------------

// The integrator wraps only the positions outside 0 < x < L, -L/2 <= y < L/2: wrap must leave
// every point inside as it is, bit for bit, up to the edges.
TEST(BoxWrap, PointsInsideAreLeftAsTheyAre) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0, 1);
  long long n = 0;
  for (const double L : {17.3, 3.0, 1.0 / 3.0, 250.0}) {
    for (const double gamma : {0.0, 0.3, -0.41, 0.5}) {
      Box b;
      b.L = L;
      b.gamma = gamma;
      const double h = 0.5 * L;
      std::vector<std::pair<double, double>> pts = {
          {std::nextafter(0.0, 1.0), -h},
          {std::nextafter(L, 0.0), std::nextafter(h, 0.0)},
          {1e-300, 0.0},
          {std::nextafter(L, 0.0), -h}};
      for (int k = 0; k < 20000; ++k) pts.push_back({u(rng) * L, (u(rng) - 0.5) * L});
      for (int k = 0; k < 100; ++k) {
        double x = std::nextafter(L, 0.0), y = std::nextafter(h, 0.0);
        for (int j = 0; j < k; ++j) x = std::nextafter(x, 0.0), y = std::nextafter(y, 0.0);
        pts.push_back({x, y});
      }
      for (const auto& [x0, y0] : pts) {
        if (!(x0 > 0 && x0 < L && y0 >= -h && y0 < h)) continue;
        double x = x0, y = y0;
        b.wrap(x, y);
        ASSERT_TRUE(same_bits(std::vector<double>{x, y}, std::vector<double>{x0, y0}))
            << x0 << " " << y0 << " L " << L << " gamma " << gamma;
        ++n;
      }
    }
  }
  EXPECT_GT(n, 300000);
}

TEST(TopTwo, AreTheTwoLargestWithNaNAsInfinite) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  for (std::size_t n : {0u, 1u, 2u, 7u, 8u, 9u, 16u, 31u, 32u, 33u, 40u, 63u, 64u, 65u, 1000u}) {
    for (int rep = 0; rep < 20; ++rep) {
      std::vector<double> m(n);
      for (double& v : m) v = rep % 3 == 0 ? std::floor(4 * u(rng)) : u(rng);  // ties too
      if (rep % 5 == 4 && n > 3) m[n / 2] = std::numeric_limits<double>::quiet_NaN();
      std::vector<double> s = m;
      for (double& v : s) v = v == v ? v : INFINITY;
      std::sort(s.begin(), s.end(), std::greater<double>());
      const TopTwo t = top_two(m.data(), n);
      EXPECT_EQ(t.m1, n > 0 ? std::max(s[0], 0.0) : 0.0) << n;
      EXPECT_EQ(t.m2, n > 1 ? std::max(s[1], 0.0) : 0.0) << n;
    }
  }
}

// Steps whose rotation angle is beyond the polynomial's range (|dt dtheta/dt| >= 0.05: the host
// spin alone at gdot = 10 gives up to 0.1) are redone with sin/cos, and the list bound's motions
// with them: the spine stays the unit vector of theta, and the list bound matches the list's own.
TEST(FusedStep, LargeRotationsAreExactAndTheirMotionsCount) {
  Configuration c = dense(1.0, 0.05, 200, 12);  // dilute: shear this fast crosses dense rods
  IntegratorParams p;
  p.gdot = 5;
  p.dt = 0.02;
  HeunIntegrator h(p, c);
  long long at_stage1 = 0;
  h.set_stage_hook([&](const Configuration&, const NeighborList& nl, const NearList*, int stage) {
    if (stage == 1) at_stage1 = nl.builds();
  });
  long long big = 0, first_stage_builds = 0;
  for (int s = 0; s < 80; ++s) {  // strain 8: later, rods pushed this hard cross
    const Configuration before = h.configuration();
    const Configuration before_u = h.user_configuration();
    // The integrator's decision at the next first stage (from its fused loops) against the
    // list's plain bound on the same state.
    const DynamicState st = h.state();
    const bool plain = h.neighbor_list().needs_rebuild(before, st.dnx, st.dny, h.strain());
    const long long b = h.list_builds();
    h.step();
    EXPECT_EQ(at_stage1 > b, plain) << "step " << s;
    first_stage_builds += plain;
    const Configuration& f = h.configuration();
    for (std::size_t k = 0; k < f.size(); ++k) {
      ASSERT_NEAR(f.ux[k], std::cos(f.theta[k]), 1e-11) << k;
      ASSERT_NEAR(f.uy[k], std::sin(f.theta[k]), 1e-11) << k;
    }
    const Configuration after_u = h.user_configuration();
    for (std::size_t i = 0; i < f.size(); ++i)
      big += std::abs(after_u.theta[i] - before_u.theta[i]) >= 0.05;
  }
  std::cout << big << " rotations beyond the polynomial, " << first_stage_builds
            << " first-stage builds\n";
  EXPECT_GT(big, 1000);
}

// Where a rotation goes beyond the polynomial's range at the second stage, the fix-up needs every
// particle's stage-2 torque, which the pass had only a slab at a time (SlabSums): it evaluates
// them again. The same run to the bit with the passes in slabs inside the evaluations and after
// them, at gdot = 5 (N = 3000), where that fix-up comes at nearly every step.
TEST(FusedStep, SlabsChangeNoBitWhereRotationsGoBeyondThePolynomial) {
  const Configuration c = dense(1.0, 0.1, 3000, 13);
  std::vector<DynamicState> end;
  long long fixed = 0;
  for (const std::size_t above : {std::size_t(0), std::numeric_limits<std::size_t>::max()}) {
    IntegratorParams p;
    p.gdot = 5;
    p.slabs_above = above;
    HeunIntegrator h(p, c);
    for (int s = 0; s < 10; ++s) {
      const Configuration before = h.user_configuration();
      h.step();
      const Configuration after = h.user_configuration();
      bool any = false;
      for (std::size_t i = 0; i < c.size(); ++i)
        any |= std::abs(after.theta[i] - before.theta[i]) >= 0.05;
      fixed += any;
    }
    end.push_back(h.state());
  }
  EXPECT_EQ(fixed, 20);  // every step of both runs had a rotation beyond 0.05
  const DynamicState &a = end[0], &b = end[1];
  EXPECT_EQ(a.config.x, b.config.x);
  EXPECT_EQ(a.config.y, b.config.y);
  EXPECT_EQ(a.config.ux, b.config.ux);
  EXPECT_EQ(a.config.uy, b.config.uy);
  EXPECT_EQ(a.config.theta, b.config.theta);
  EXPECT_EQ(a.dnx, b.dnx);
  EXPECT_EQ(a.dny, b.dny);
  EXPECT_EQ(a.order, b.order);
}

// The list checks see every particle's motion (NeighborList's m_i: the non-affine displacement
// since the build plus the sweep of the spine tips), worked out here from the stages' own states:
// at the predictor from the reference kernel's stage-1 forces, at the step's end from the state
// it leaves; the two largest, bit for bit. At gdot = 5 a rod's angle in a stage is about
// 0.05 (1 - e cos 2 theta): some rotate beyond the polynomial's range and others not, so the
// passes and their fix-ups (which recompute every motion) both count. N = 3000, with the passes
// in slabs inside the evaluations and after them.
TEST(FusedStep, TheListChecksSeeEveryParticlesMotion) {
  const auto motion = [](double dx, double dy, double A, double ux, double uy, double rx,
                         double ry) {
    const double ex = ux - rx, ey = uy - ry;
    return std::sqrt(dx * dx + dy * dy) + A * std::sqrt(ex * ex + ey * ey);
  };
  const auto top = [](std::vector<double> m) {
    std::sort(m.begin(), m.end(), std::greater<double>());
    return TopTwo{m[0], m[1]};
  };
  for (const bool planted : {false, true})
    for (const std::size_t above : {std::size_t(0), std::numeric_limits<std::size_t>::max()}) {
      const Configuration c = dense(1.0, 0.1, 3000, 13);
      const std::size_t n = c.size();
      IntegratorParams p;
      p.gdot = 5;
      p.slabs_above = above;
      // Planted: a rod along the flow (its angle well inside the polynomial's range) starts with a
      // displacement of 0.12 since the build, so that the largest motion is one that only the
      // fix-up's recomputation of every motion gets right.
      DynamicState start = HeunIntegrator(p, c).state();
      if (planted) {
        std::size_t k = 0;
        while (std::cos(2 * start.config.theta[k]) < 0.95) ++k;
        start.dnx[k] = 0.12;
      }
      HeunIntegrator h(p, start);
      Configuration c1, c2;
      NeighborList::Reference ref1, ref2;
      long long b1 = 0, b2 = 0;
      ForceResult f1;
      h.set_stage_hook(
          [&](const Configuration& cfg, const NeighborList& nl, const NearList*, int stage) {
            if (stage == 1) {
              c1 = cfg, ref1 = nl.reference(), b1 = nl.builds();
              compute_forces(cfg, nl, KernelKind::Reference, Extras::No, f1);
            } else {
              c2 = cfg, ref2 = nl.reference(), b2 = nl.builds();
            }
          });
      long long big = 0, checked = 0;
      // Only the first predictor has the planted displacement: the list is rebuilt at every
      // predictor here (dg r_c is above the skin), which starts the displacements afresh.
      double first_at_pred = 0;
      for (int s = 0; s < (planted ? 3 : 30); ++s) {  // strain 3 (at 3.5 two rods cross)
        const DynamicState before = h.state();
        const Configuration before_u = h.user_configuration();
        const long long builds = h.list_builds();
        h.step();
        const bool built1 = b1 > builds, built2 = b2 > b1;
        if (built1 && built2) continue;  // the order between the stages is not seen here
        // Where the predictor's list was built (and the particles sorted), c2's index k is c1's
        // index at[k].
        std::vector<std::size_t> at(n);
        std::vector<std::size_t> was(n);
        for (std::size_t j = 0; j < n; ++j) was[std::size_t(before.order[j])] = j;
        for (std::size_t k = 0; k < n; ++k) at[k] = built2 ? was[std::size_t(h.order()[k])] : k;
        const Mobility mob = Mobility::of(c1);
        std::vector<double> m(n);
        for (std::size_t k = 0; k < n; ++k) {
          const std::size_t j = at[k];
          const double dx = (built1 ? 0.0 : before.dnx[j]) + p.dt * f1.fx[j] * mob.inv_area[j];
          const double dy = (built1 ? 0.0 : before.dny[j]) + p.dt * f1.fy[j] * mob.inv_area[j];
          m[k] = motion(dx, dy, c1.A[j], c2.ux[k], c2.uy[k], ref1.ux[j], ref1.uy[j]);
        }
        const TopTwo at_pred = top(m), seen = h.predictor_motions();
        if (s == 0) first_at_pred = seen.m1;
        EXPECT_EQ(at_pred.m1, seen.m1) << "step " << s;
        EXPECT_EQ(at_pred.m2, seen.m2) << "step " << s;
        const DynamicState after = h.state();
        const Configuration& f = after.config;
        for (std::size_t i = 0; i < n; ++i)
          m[i] =
              motion(after.dnx[i], after.dny[i], f.A[i], f.ux[i], f.uy[i], ref2.ux[i], ref2.uy[i]);
        const TopTwo at_end = top(m), next = h.step_motions();
        EXPECT_EQ(at_end.m1, next.m1) << "step " << s;
        EXPECT_EQ(at_end.m2, next.m2) << "step " << s;
        ++checked;
        const Configuration after_u = h.user_configuration();
        for (std::size_t i = 0; i < n; ++i)
          big += std::abs(after_u.theta[i] - before_u.theta[i]) >= 0.05;
      }
      EXPECT_GT(checked, planted ? 2 : 20) << above;
      std::cout << big << " rotations beyond the polynomial in " << checked << " steps\n";
      EXPECT_GT(big, 100 * checked) << above;
      EXPECT_LT(big, (n - 100) * checked) << above;
      if (planted) {
        EXPECT_GT(first_at_pred, 0.12) << above;
      }
    }
}

// --- (c) ---------------------------------------------------------------------------------------

TEST(Reorder, StartInUserLabelsIsTheStartBitForBit) {
  const Configuration c = dense(1.0, 0.85, 400, 21);
  IntegratorParams p;
  HeunIntegrator h(p, c);
  EXPECT_TRUE(same_bits(h.user_configuration(), c));
  EXPECT_EQ(h.reorders(), 1);  // sorted at the start: the relaxed placement is in random order
  EXPECT_NE(h.order(), identity_order(c.size()));
}

// The same start integrated without reordering, with it at list builds and with it (and a list
// build) at every step: per label, the same particle (its shape) on the same trajectory. Sums
// over pairs run in other orders, so trajectories differ by rounding, which the dense flow
// amplifies slowly; over these steps the differences stay below 1e-14 (measured), while a label
// given to another particle would be off by a particle's size.
TEST(Reorder, ChangesNoLabel) {
  for (const double alpha : {0.01, 4.0}) {
    const Configuration c = dense(alpha, alpha > 1 ? 0.9 : 0.85, alpha > 1 ? 200 : 500, 8);
    IntegratorParams p;
    p.gdot = 1e-2;
    IntegratorParams off = p, every = p;
    off.reorder = Reorder::Off;
    every.reorder = Reorder::EveryStep;
    HeunIntegrator h0(off, c), h1(p, c), h2(every, c);
    const int steps = 400;
    for (int s = 0; s < steps; ++s) h0.step(), h1.step(), h2.step();
    EXPECT_EQ(h0.reorders(), 0);
    EXPECT_GE(h1.reorders(), 3) << "too few list builds";
    // Forced at every step, a sort that changes nothing is not counted.
    EXPECT_GT(h2.reorders(), h1.reorders());
    std::cout << "alpha " << alpha << ": reorders " << h1.reorders() << " at list builds ("
              << h1.list_builds() << " builds), " << h2.reorders() << " forced\n";
    const Configuration u0 = h0.user_configuration();
    EXPECT_EQ(h0.order(), identity_order(c.size()));
    EXPECT_TRUE(same_bits(u0.x, h0.configuration().x));
    for (const HeunIntegrator* h : {&h1, &h2}) {
      EXPECT_TRUE(is_permutation(h->order(), c.size()));
      const Configuration u = h->user_configuration();
      // The particles behind the labels: internal index k is label order[k] with its shape.
      for (std::size_t k = 0; k < c.size(); ++k) {
        const std::size_t i = std::size_t(h->order()[k]);
        ASSERT_EQ(h->configuration().R[k], c.R[i]);
        ASSERT_EQ(h->configuration().x[k], u.x[i]);
      }
      EXPECT_TRUE(same_bits(u.R, c.R) && same_bits(u.A, c.A));
      double worst = 0, worst_theta = 0;
      for (std::size_t i = 0; i < c.size(); ++i) {
        double dx = u.x[i] - u0.x[i], dy = u.y[i] - u0.y[i];
        u.box.nearest_image(dx, dy);
        worst = std::max(worst, std::hypot(dx, dy));
        worst_theta = std::max(worst_theta, std::abs(u.theta[i] - u0.theta[i]));
      }
      std::cout << "  largest difference per label: position " << worst << ", angle " << worst_theta
                << "\n";
      EXPECT_LT(worst, 1e-10);
      EXPECT_LT(worst_theta, 1e-10);
      // The other particles are far: a label swapped with its neighbour would be seen.
      EXPECT_EQ(u.box.gamma, u0.box.gamma);
    }
  }
}

// --- (d) ---------------------------------------------------------------------------------------

// Every measured quantity of one sample, taken on a state and on the same state with its
// particles in another order: sums in another order round differently, counts are the same.
TEST(Reorder, NoMeasuredQuantityDependsOnLabels) {
  for (const double alpha : {0.0, 1.0, 4.0}) {
    Configuration c = dense(alpha, alpha > 1 ? 0.9 : 0.86, 300, 17);
    IntegratorParams p;
    p.reorder = Reorder::Off;
    HeunIntegrator h(p, c);
    for (int s = 0; s < 200; ++s) h.step();  // sheared a little: anisotropic contacts
    c = h.configuration();
    std::vector<std::int32_t> perm = identity_order(c.size());
    std::mt19937 rng(unsigned(alpha * 10) + 1);
    std::shuffle(perm.begin(), perm.end(), rng);
    Configuration q = c;
    gather(q, perm);
    ArrayMap saved[2];
    ArrayMap results[2];
    std::vector<double> row[2];
    for (int v = 0; v < 2; ++v) {
      const Configuration& cc = v ? q : c;
      NeighborList nl(p.skin);
      nl.build(cc, h.strain());
      ForceResult f;
      compute_forces(cc, nl, KernelKind::Fast, Extras::Yes, f);
      const Mobility mob = Mobility::of(cc);
      Rates r;
      compute_rates(cc, f, mob, p.gdot, r);
      Sampler smp(mob, p.gdot, alpha, ContactMeasurementOptions{});
      for (int k = 0; k < 3; ++k) smp.observe(cc, nl, nullptr, f, r, h.strain(), h.steps());
      smp.save(saved[v]);
      smp.results(results[v]);
      for (const std::string& name : smp.series().names())
        row[v].push_back(smp.series().column(name).back());
    }
    auto close = [](const std::vector<double>& a, const std::vector<double>& b) {
      if (a.size() != b.size()) return false;
      for (std::size_t k = 0; k < a.size(); ++k) {
        if (std::isnan(a[k]) && std::isnan(b[k])) continue;
        if (!(std::abs(a[k] - b[k]) <= 1e-9 * (1 + std::abs(a[k])))) return false;
      }
      return true;
    };
    for (int part = 0; part < 2; ++part) {
      const ArrayMap& a = part ? results[0] : saved[0];
      const ArrayMap& b = part ? results[1] : saved[1];
      ASSERT_EQ(a.size(), b.size());
      for (const auto& [k, va] : a) {
        ASSERT_TRUE(b.count(k)) << k;
        EXPECT_TRUE(close(va, b.at(k))) << "alpha " << alpha << ": " << k;
      }
    }
    EXPECT_TRUE(close(row[0], row[1])) << "alpha " << alpha << ": the sample's series row";
  }
}

// --- (e) ---------------------------------------------------------------------------------------

TEST(Reorder, RestoredJustBeforeAReorderContinuesBitForBit) {
  const Configuration c = dense(1.0, 0.86, 400, 30);
  IntegratorParams p;
  p.gdot = 1e-2;
  HeunIntegrator straight(p, c);
  DynamicState before;
  long long at = -1;
  for (int s = 0; s < 3000 && at < 0; ++s) {
    const DynamicState st = straight.state();
    const long long r = straight.reorders();
    straight.step();
    if (straight.reorders() > r) before = st, at = st.step;
  }
  ASSERT_GE(at, 0) << "no reorder in 3000 steps";
  EXPECT_NE(before.order, identity_order(c.size()));  // reordered at the start already
  HeunIntegrator restored(p, before);
  for (long long s = at; s < at + 500; ++s) restored.step();
  for (long long s = at + 1; s < at + 500; ++s) straight.step();
  EXPECT_EQ(restored.reorders(), straight.reorders() - 1);  // all but the start's
  EXPECT_TRUE(same_bits(restored.state(), straight.state()));
  EXPECT_NE(restored.state().order, before.order);
  // A state without an order (as written before orders were kept) is the identity order.
  DynamicState plain = before;
  plain.order.clear();
  HeunIntegrator identity(p, plain);
  EXPECT_EQ(identity.order(), identity_order(c.size()));
  DynamicState broken = before;
  broken.order[0] = broken.order[1];
  EXPECT_THROW(HeunIntegrator(p, broken), Error);
}

}  // namespace
}  // namespace sphero
