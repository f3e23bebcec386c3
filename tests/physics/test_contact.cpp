// The contact law: hand-built contacts with known answers, forces and torques as minus the
// finite-difference gradient of the pair energy for random touching pairs of every contact type,
// Newton's third law, angular-momentum balance, the contact-type rule against an independent
// implementation of the specification's rule, and the side-to-side midpoint rule.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "random_configs.hpp"
#include "sphero/forces/contact.hpp"

namespace sphero {
namespace {

using test::make_pair;

// --- Hand-built cases --------------------------------------------------------------------------

TEST(ContactLaw, TipToSideKnownAnswer) {
  // i along x (A_i = 1, R_i = 0.5); j vertical (A_j = 1, R_j = 0.7) with its upper tip at
  // (0.3, -0.8): r_j = (0.3, -1.8), d = r_i - r_j = (-0.3, 1.8). d_ij = 1.2, r = 0.8.
  const SpinePair p{-0.3, 1.8, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0};
  Contact c;
  ASSERT_EQ(evaluate_contact(p, 0.5, 0.7, c), ContactStatus::Touching);
  EXPECT_EQ(c.type, ContactType::TipToSide);
  EXPECT_NEAR(c.r, 0.8, 1e-15);
  EXPECT_DOUBLE_EQ(c.d, 1.2);
  EXPECT_NEAR(c.s, 0.3, 1e-15);
  EXPECT_DOUBLE_EQ(c.t, 1.0);
  EXPECT_NEAR(c.nx, 0.0, 1e-15);
  EXPECT_NEAR(c.ny, 1.0, 1e-15);  // from j towards i
  const double f = (1 / 1.2) * (1 - 0.8 / 1.2);
  EXPECT_NEAR(c.fx, 0.0, 1e-15);
  EXPECT_NEAR(c.fy, f, 1e-15);
  EXPECT_NEAR(c.energy, 0.5 * (1 - 0.8 / 1.2) * (1 - 0.8 / 1.2), 1e-15);
  // Contact point c = P_i - (R_i/d)(P_i - P_j) = (0.3, 0) - (0.5/1.2)(0, 0.8).
  const double cy = -0.5 / 1.2 * 0.8;
  EXPECT_NEAR(c.arm_ix, 0.3, 1e-15);
  EXPECT_NEAR(c.arm_iy, cy, 1e-15);
  EXPECT_NEAR(c.arm_jx, 0.0, 1e-15);  // c - r_j
  EXPECT_NEAR(c.arm_jy, cy + 1.8, 1e-15);
  EXPECT_NEAR(c.torque_i, 0.3 * f, 1e-15);  // (s_ij x F)_z
  EXPECT_NEAR(c.torque_j, 0.0, 1e-15);      // the force on j points along its spine
  EXPECT_TRUE(c.on_flat_i);
  EXPECT_FALSE(c.on_flat_j);
  EXPECT_FALSE(c.parallel_midpoint);
}

TEST(ContactLaw, TipToTipKnownAnswer) {
  // i along x; j at 45 degrees with its lower end at (1.3, 0.4), pointing away from i.
  const double a = kPi / 4;
  const double ujx = std::cos(a), ujy = std::sin(a);
  const double rjx = 1.3 + ujx, rjy = 0.4 + ujy;  // lower end at t = -1
  const SpinePair p{-rjx, -rjy, 1.0, 0.0, ujx, ujy, 1.0, 1.0};
  Contact c;
  ASSERT_EQ(evaluate_contact(p, 0.5, 0.5, c), ContactStatus::Touching);
  EXPECT_EQ(c.type, ContactType::TipToTip);
  EXPECT_NEAR(c.r, 0.5, 1e-15);
  EXPECT_DOUBLE_EQ(c.s, 1.0);
  EXPECT_DOUBLE_EQ(c.t, -1.0);
  EXPECT_NEAR(c.nx, -0.6, 1e-15);
  EXPECT_NEAR(c.ny, -0.8, 1e-15);
  EXPECT_NEAR(c.fx, -0.6 * 0.5, 1e-15);  // (1/d)(1 - r/d) = 0.5 for d = 1, r = 0.5
  EXPECT_NEAR(c.fy, -0.8 * 0.5, 1e-15);
  // Contact point halfway between the two ends (equal radii): (1.15, 0.2).
  EXPECT_NEAR(c.arm_ix, 1.15, 1e-15);
  EXPECT_NEAR(c.arm_iy, 0.2, 1e-15);
  EXPECT_NEAR(c.torque_i, 1.15 * c.fy - 0.2 * c.fx, 1e-15);
  EXPECT_FALSE(c.on_flat_i);
  EXPECT_FALSE(c.on_flat_j);
}

TEST(ContactLaw, ParallelOverlapUsesMidpointOfOverlap) {
  // i along x at the origin (A = 1); j parallel or antiparallel at (0.5, -0.8). The overlap is
  // x in [-0.5, 1]; its middle x = 0.25 is P_i = (0.25, 0) and P_j = (0.25, -0.8).
  for (const double thj : {0.0, kPi, 1e-9, kPi - 5e-9}) {  // |sin| = 0, 0, 1e-9, 5e-9 < 1e-8
    const double ujx = std::cos(thj), ujy = std::sin(thj);
    const SpinePair p{-0.5, 0.8, 1.0, 0.0, ujx, ujy, 1.0, 1.0};
    Contact c;
    ASSERT_EQ(evaluate_contact(p, 0.5, 0.7, c), ContactStatus::Touching);
    EXPECT_EQ(c.type, ContactType::SideToSide) << thj;
    EXPECT_TRUE(c.parallel_midpoint) << thj;
    // Tolerance: exact for thj = 0, pi; the tilts (<= 5e-9, arms <= 1.5) move the projections
    // and distances by <= 1e-8.
    const double tol = thj == 0.0 || thj == kPi ? 1e-14 : 1e-8;
    EXPECT_NEAR(c.s, 0.25, tol);
    EXPECT_NEAR(0.5 + c.t * ujx, 0.25, tol);  // x of P_j
    EXPECT_NEAR(c.r, 0.8, tol);
    EXPECT_NEAR(c.nx, 0.0, tol);
    EXPECT_NEAR(c.ny, 1.0, 1e-15);
    // The stretches are exactly the overlap on each spine.
    EXPECT_NEAR(c.on_i.lo, -0.5, tol);
    EXPECT_NEAR(c.on_i.hi, 1.0, tol);
    const double jlo = ujx > 0 ? -1.0 : -0.5, jhi = ujx > 0 ? 0.5 : 1.0;
    EXPECT_NEAR(c.on_j.lo, jlo, tol);
    EXPECT_NEAR(c.on_j.hi, jhi, tol);
    EXPECT_TRUE(c.on_flat_i);
    EXPECT_TRUE(c.on_flat_j);
    const double f = (1 / 1.2) * (1 - c.r / 1.2);
    EXPECT_NEAR(c.fy, f, 1e-15);
    EXPECT_NEAR(c.torque_i, 0.25 * f, tol);
    // Torque on j about its centre (0.5, -0.8) from the force -F at x = 0.25: (0.25-0.5)(-f).
    EXPECT_NEAR(c.torque_j, 0.25 * f, tol);
  }
}

TEST(ContactLaw, NearlyParallelActsAtTheCloserEnd) {
  // As above but j turned about its centre by +-2e-8 (|sin| just above 1e-8) or +-1e-6: the
  // stretch ends are the end x = 1 of i and the end x = -0.5 of j. Turning j by tilt > 0 lifts
  // its right part towards i, so the closer end is that of i: s = 1, t = (0.5, 0.8).u_j, r = the
  // distance of (1, 0) from j's line, |(0.5, 0.8) x u_j|. Turning by tilt < 0 lifts j's left end
  // (t = -1) to y = -0.8 - sin(tilt): r = 0.8 + sin(tilt), s = 0.5 - cos(tilt).
  for (const double tilt : {2e-8, -2e-8, 1e-6, -1e-6}) {
    const double ujx = std::cos(tilt), ujy = std::sin(tilt);
    const SpinePair p{-0.5, 0.8, 1.0, 0.0, ujx, ujy, 1.0, 1.0};
    Contact c;
    ASSERT_EQ(evaluate_contact(p, 0.5, 0.7, c), ContactStatus::Touching);
    EXPECT_EQ(c.type, ContactType::SideToSide);
    EXPECT_FALSE(c.parallel_midpoint) << tilt;
    if (tilt > 0) {
      EXPECT_DOUBLE_EQ(c.s, 1.0);
      EXPECT_NEAR(c.t, 0.5 * ujx + 0.8 * ujy, 1e-15);
      EXPECT_NEAR(c.r, 0.8 * ujx - 0.5 * ujy, 1e-15);
    } else {
      EXPECT_NEAR(c.s, 0.5 - ujx, 1e-15);
      EXPECT_DOUBLE_EQ(c.t, -1.0);
      EXPECT_NEAR(c.r, 0.8 + ujy, 1e-15);
    }
    EXPECT_LT(c.r, 0.8);  // the closer end
    // The end with the smaller distance of the stretch is the force point.
    EXPECT_NEAR(c.r, std::min(c.on_i.end_distance_lo, c.on_i.end_distance_hi), 1e-15);
  }
}

TEST(ContactLaw, CrossedAndApart) {
  Contact c;
  // X-shaped.
  EXPECT_EQ(evaluate_contact(make_pair(0.1, -0.2, 0.3, 1.9, 1.0, 1.0), 0.5, 0.5, c),
            ContactStatus::Crossed);
  // T-shaped, exactly touching.
  EXPECT_EQ(evaluate_contact({-0.3, 1.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0}, 0.5, 0.5, c),
            ContactStatus::Crossed);
  // Collinear overlap on an oblique line (rounding leaves r ~ 1e-16, never exactly 0).
  {
    const double th = 0.3, ux = std::cos(th), uy = std::sin(th);
    EXPECT_EQ(evaluate_contact({-1.7 * ux, -1.7 * uy, ux, uy, ux, uy, 1.0, 1.0}, 0.5, 0.5, c),
              ContactStatus::Crossed);
  }
  // Oblique T: the tip of j exactly on the side of i (r ~ 1e-16 after rounding, and the normal
  // w / r would point anywhere).
  {
    const double thi = 0.4, thj = 1.5;
    const test::Vec ui{std::cos(thi), std::sin(thi)}, uj{std::cos(thj), std::sin(thj)};
    const test::Vec ri{3.1, -2.7};
    const test::Vec rj = (ri + 0.37 * ui) - 0.9 * uj;  // tip t = +0.9 at s = 0.37 on i
    const SpinePair p{ri.x - rj.x, ri.y - rj.y, ui.x, ui.y, uj.x, uj.y, 1.0, 0.9};
    EXPECT_EQ(evaluate_contact(p, 0.5, 0.5, c), ContactStatus::Crossed);
    // Antiparallel collinear overlap on an oblique line.
    const double ux = std::cos(2.2), uy = std::sin(2.2);
    EXPECT_EQ(evaluate_contact({-0.7 * ux, -0.7 * uy, ux, uy, -ux, -uy, 1.0, 1.3}, 0.5, 0.5, c),
              ContactStatus::Crossed);
  }
  // Exactly parallel, side by side at r = 0 (the midpoint rule would divide by r = 0).
  EXPECT_EQ(evaluate_contact({-0.5, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0}, 0.5, 0.5, c),
            ContactStatus::Crossed);
  // Coincident disks.
  EXPECT_EQ(evaluate_contact({0, 0, 1, 0, 1, 0, 0, 0}, 0.5, 0.5, c), ContactStatus::Crossed);
  // Apart: r >= d (r = d exactly is not a contact).
  EXPECT_EQ(evaluate_contact({1.0, 0.0, 1, 0, 1, 0, 0, 0}, 0.5, 0.5, c), ContactStatus::Apart);
  EXPECT_EQ(evaluate_contact({1.2, 0.0, 1, 0, 1, 0, 0, 0}, 0.5, 0.7, c), ContactStatus::Apart);
  EXPECT_EQ(evaluate_contact({0.0, 1.3, 1, 0, 1, 0, 2, 2}, 0.5, 0.7, c), ContactStatus::Apart);
  EXPECT_EQ(evaluate_contact({0.0, 1.1, 1, 0, 1, 0, 2, 2}, 0.5, 0.7, c), ContactStatus::Touching);
}

// --- Energy gradient ---------------------------------------------------------------------------

// Pair energy (1/2)(1 - r/d)^2 with r from closest_points, as a function of the coordinates
// (x_i, y_i, theta_i, x_j, y_j, theta_j); only differences of positions matter.
struct PairState {
  std::array<double, 6> q;  // x_i, y_i, theta_i, x_j, y_j, theta_j
  double Ai, Aj, Ri, Rj;
  SpinePair pair() const { return make_pair(q[0] - q[3], q[1] - q[4], q[2], q[5], Ai, Aj); }
};
double pair_energy(const PairState& s) {
  const ClosestPoints cp = closest_points(s.pair());
  if (cp.crossed) return std::numeric_limits<double>::quiet_NaN();
  const double d = s.Ri + s.Rj;
  return cp.r < d ? 0.5 * (1 - cp.r / d) * (1 - cp.r / d) : 0.0;
}
// Minus the central-difference gradient: (F_ix, F_iy, tau_i, F_jx, F_jy, tau_j).
std::array<double, 6> minus_gradient(const PairState& s, double h) {
  std::array<double, 6> g{};
  for (std::size_t k = 0; k < 6; ++k) {
    PairState a = s, b = s;
    a.q[k] += h, b.q[k] -= h;
    g[k] = -(pair_energy(a) - pair_energy(b)) / (2 * h);
  }
  return g;
}

// The closest points sit at a kink of r (two different candidate point pairs nearly tie) where
// central differences straddling the kink do not converge to either one-sided derivative. With
// h = 1e-6 every spine point moves by at most (1 + A) h < 4e-6, so two candidate distances move
// apart by < 8e-6: a gap of 2e-5 to the next distinct candidate guarantees that the same
// candidate wins at every evaluation.
bool near_kink(const SpinePair& p) {
  const auto cand = test::naive_candidates(p);
  std::size_t best = 0;
  for (std::size_t k = 1; k < cand.size(); ++k)
    if (cand[k].r < cand[best].r) best = k;
  for (std::size_t k = 0; k < cand.size(); ++k) {
    if (k == best) continue;
    const bool same_points =
        std::abs(cand[k].s - cand[best].s) < 1e-9 && std::abs(cand[k].t - cand[best].t) < 1e-9;
    if (!same_points && cand[k].r < cand[best].r + 2e-5) return true;
  }
  return false;
}

struct TypeCounts {
  int tip_tip = 0, tip_side = 0, side_side = 0, skipped = 0;
};

// Draws random touching pairs until every contact type has been checked `per_type` times.
// h = 1e-6: truncation error h^2 E'''/6 with E''' ~ 1/(d r^2) (the curvature of the distance),
// so r >= 0.01 keeps it below 2e-9; rounding ~ eps E / h ~ 1e-10. Forces are O(1) and torques
// O(A + R) = O(3): a 1e-7 tolerance is comfortably above both and far below any wrong term.
void check_gradient(double Amax, int per_type, std::uint64_t seed, bool disks, TypeCounts& n) {
  test::Rng rng(seed);
  n = TypeCounts{};
  const double h = 1e-6, tol = 1e-7;
  for (int draw = 0; draw < 400000; ++draw) {
    if (disks ? n.tip_tip >= per_type
              : (n.tip_tip >= per_type && n.tip_side >= per_type && n.side_side >= per_type))
      break;
    SpinePair p0 = test::random_spine_pair(rng, Amax, 2.0);
    if (disks) p0.Ai = p0.Aj = 0;
    const double Ri = rng.chance(0.5) ? 0.5 : 0.7, Rj = rng.chance(0.5) ? 0.5 : 0.7;
    const PairState s{{p0.dx, p0.dy, std::atan2(p0.uiy, p0.uix), 0, 0, std::atan2(p0.ujy, p0.ujx)},
                      p0.Ai,
                      p0.Aj,
                      Ri,
                      Rj};
    const SpinePair p = s.pair();
    Contact c;
    if (evaluate_contact(p, s.Ri, s.Rj, c) != ContactStatus::Touching) continue;
    int* counter = c.type == ContactType::TipToTip    ? &n.tip_tip
                   : c.type == ContactType::TipToSide ? &n.tip_side
                                                      : &n.side_side;
    if (*counter >= per_type) continue;
    // Skip (and count) pairs within reach of a kink of r, within r < 0.01 of crossing (large
    // curvature, see above), and within 1e-4 of r = d (E is only C^1 there).
    if (near_kink(p) || c.r < 1e-2 || c.d - c.r < 1e-4) {
      ++n.skipped;
      continue;
    }
    ++*counter;
    const auto g = minus_gradient(s, h);
    const std::array<double, 6> law{c.fx, c.fy, c.torque_i, -c.fx, -c.fy, c.torque_j};
    for (std::size_t k = 0; k < 6; ++k)
      ASSERT_NEAR(law[k], g[k], tol * (1 + std::abs(g[k])))
          << "component " << k << " type " << to_string(c.type) << " draw " << draw << " r=" << c.r
          << " d=" << c.d;
  }
}

TEST(ContactLaw, ForcesAndTorquesAreMinusEnergyGradientAllTypes) {
  const int per_type = 1500;
  for (const double Amax : {0.02, 0.7, 2.8}) {  // alpha up to 0.04, 1.4, 5.6
    TypeCounts n;
    check_gradient(Amax, per_type, 31 + std::uint64_t(Amax * 100), false, n);
    if (HasFatalFailure()) return;
    EXPECT_EQ(n.tip_tip, per_type) << "Amax=" << Amax;
    EXPECT_EQ(n.tip_side, per_type) << "Amax=" << Amax;
    EXPECT_EQ(n.side_side, per_type) << "Amax=" << Amax;
    // Skips are a minority (at the smallest spines the four candidates are always close, so
    // more are skipped there): the test is not hollow.
    EXPECT_LT(n.skipped, 3 * per_type) << "Amax=" << Amax;
  }
}

TEST(ContactLaw, DiskForcesAreMinusEnergyGradient) {
  TypeCounts n;
  check_gradient(0.0, 2000, 37, true, n);
  if (HasFatalFailure()) return;
  EXPECT_EQ(n.tip_tip, 2000);  // disks are reported as tip-to-tip (type undefined)
  // Torques of disks vanish.
  test::Rng rng(38);
  for (int k = 0; k < 1000; ++k) {
    const SpinePair p = make_pair(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-3, 3),
                                  rng.uniform(-3, 3), 0, 0);
    Contact c;
    if (evaluate_contact(p, 0.5, 0.7, c) != ContactStatus::Touching) continue;
    EXPECT_NEAR(c.torque_i, 0.0, 1e-16);
    EXPECT_NEAR(c.torque_j, 0.0, 1e-16);
    EXPECT_NEAR(c.r, std::hypot(p.dx, p.dy), 1e-15);
    EXPECT_FALSE(c.on_flat_i);
  }
}

// At exactly parallel spines r has a kink in the angles (the closer end switches sides), so the
// central difference there is the mean of the two one-sided derivatives -- which is what the
// midpoint rule gives (force point in the middle of the overlap). Error O(h) from the curvature
// of r: h = 1e-6 gives ~1e-6, so 1e-5.
TEST(ContactLaw, MidpointRuleIsTheCentralDerivativeAtExactlyParallel) {
  for (const double thj : {0.0, kPi}) {
    for (const double shift : {0.5, -0.7, 1.3, 0.0}) {
      const PairState s{{0.0, 0.0, 0.0, shift, -0.8, thj}, 1.0, 0.8, 0.5, 0.7};
      Contact c;
      ASSERT_EQ(evaluate_contact(s.pair(), s.Ri, s.Rj, c), ContactStatus::Touching);
      ASSERT_TRUE(c.parallel_midpoint);
      const auto g = minus_gradient(s, 1e-6);
      const std::array<double, 6> law{c.fx, c.fy, c.torque_i, -c.fx, -c.fy, c.torque_j};
      for (std::size_t k = 0; k < 6; ++k)
        EXPECT_NEAR(law[k], g[k], 1e-5) << "component " << k << " shift " << shift;
    }
  }
}

// --- Symmetries and balances ------------------------------------------------------------------

TEST(ContactLaw, NewtonThirdLawAndAngularMomentumBalance) {
  test::Rng rng(39);
  int touching = 0;
  for (int k = 0; k < 40000; ++k) {
    const SpinePair p = test::random_spine_pair(rng);
    const double Ri = rng.chance(0.5) ? 0.5 : 0.7, Rj = rng.chance(0.5) ? 0.5 : 0.7;
    Contact c, cs;
    const ContactStatus st = evaluate_contact(p, Ri, Rj, c);
    const ContactStatus sts = evaluate_contact(swapped(p), Rj, Ri, cs);
    ASSERT_EQ(st, sts) << k;
    if (st != ContactStatus::Touching) continue;
    ++touching;
    // Swapping the labels: the force on j is minus the force on i, torques swap, energy equal.
    // (A tie between candidates could pick different points in the two orders: skip those.)
    // The two orders round P_i - P_j differently, by ~eps times the lengths involved; the normal
    // n = w / r then differs by that over r (deep contacts have r ~ 1e-3).
    const double scale = std::abs(p.dx) + std::abs(p.dy) + p.Ai + p.Aj + 1;
    const double tol = 1e-14 * scale * (1 + 1 / c.r);
    if (!near_kink(p)) {
      EXPECT_NEAR(cs.fx, -c.fx, tol);
      EXPECT_NEAR(cs.fy, -c.fy, tol);
      EXPECT_NEAR(cs.torque_i, c.torque_j, tol * scale);
      EXPECT_NEAR(cs.torque_j, c.torque_i, tol * scale);
      EXPECT_NEAR(cs.energy, c.energy, 1e-14);
    }
    // Total angular momentum: tau_i + tau_j + (r_i - r_j) x F_ij = 0. Rounding: arms up to ~8,
    // forces ~1.
    EXPECT_NEAR(c.torque_i + c.torque_j + (p.dx * c.fy - p.dy * c.fx), 0.0, 1e-13);
    // Arms: both reach the same contact point c = P_i - (R_i/d)(P_i - P_j).
    EXPECT_NEAR(c.arm_jx - c.arm_ix, p.dx, 1e-14);
    EXPECT_NEAR(c.arm_jy - c.arm_iy, p.dy, 1e-14);
    const double wx = c.r * c.nx, wy = c.r * c.ny;
    EXPECT_NEAR(c.arm_ix, c.s * p.uix - Ri / c.d * wx, 1e-14);
    EXPECT_NEAR(c.arm_iy, c.s * p.uiy - Ri / c.d * wy, 1e-14);
    // Force and energy magnitudes; n is a unit vector from P_j to P_i.
    EXPECT_NEAR(std::hypot(c.nx, c.ny), 1.0, 1e-14);
    EXPECT_NEAR(std::hypot(c.fx, c.fy), (1 / c.d) * (1 - c.r / c.d), 1e-14);
    EXPECT_NEAR(c.energy, 0.5 * (1 - c.r / c.d) * (1 - c.r / c.d), 1e-15);
    EXPECT_EQ(c.d, Ri + Rj);
    EXPECT_EQ(c.on_flat_i, std::abs(c.s) < p.Ai);
    EXPECT_EQ(c.on_flat_j, std::abs(c.t) < p.Aj);
  }
  EXPECT_GT(touching, 10000);
}

// The contact type against an independent implementation of the specification's rule (SPEC
// section 1): side-to-side when the projection of spine j onto i's axis, clipped to i, is a
// stretch lo < hi both of whose spine ends lie within d of the other spine; otherwise tip-to-tip
// when the closest points are an end of both spines, else tip-to-side. Cases within 1e-9 of a
// decision boundary are decided by rounding and skipped.
// The side-to-side rule seen from spine i (SPEC section 1).
bool naive_side_from_i(const SpinePair& p, double d, bool& ambiguous) {
  const double cosij = p.uix * p.ujx + p.uiy * p.ujy;
  const double centre = -(p.dx * p.uix + p.dy * p.uiy);
  const double e1 = centre + p.Aj * cosij, e2 = centre - p.Aj * cosij;  // ends t = +Aj, -Aj
  const double t_lo = e1 < e2 ? p.Aj : -p.Aj;
  const double lo_raw = std::min(e1, e2), hi_raw = std::max(e1, e2);
  const double lo = std::max(lo_raw, -p.Ai), hi = std::min(hi_raw, p.Ai);
  const double dlo =
      lo_raw <= -p.Ai ? test::naive_end_of_i_to_j(p, -p.Ai) : test::naive_end_of_j_to_i(p, t_lo);
  const double dhi =
      hi_raw >= p.Ai ? test::naive_end_of_i_to_j(p, p.Ai) : test::naive_end_of_j_to_i(p, -t_lo);
  if (std::abs(hi - lo) < 1e-9 || std::abs(lo_raw + p.Ai) < 1e-9 ||
      std::abs(hi_raw - p.Ai) < 1e-9 || std::abs(dlo - d) < 1e-9 || std::abs(dhi - d) < 1e-9)
    ambiguous = true;
  return lo < hi && dlo < d && dhi < d;
}

// Side-to-side when the rule holds from either spine (labels must not matter), else by the
// closest points.
ContactType naive_type(const SpinePair& p, double d, bool& ambiguous) {
  ambiguous = false;
  const bool side_i = naive_side_from_i(p, d, ambiguous);
  const bool side_j = naive_side_from_i(swapped(p), d, ambiguous);
  if (side_i || side_j) return ContactType::SideToSide;
  auto cand = test::naive_candidates(p);
  std::sort(cand.begin(), cand.end(), [](auto a, auto b) { return a.r < b.r; });
  auto at_end = [](double v, double A) { return std::abs(v) >= A; };
  auto near_end = [](double v, double A) { return std::abs(std::abs(v) - A) < 1e-9; };
  const auto& b = cand[0];
  if ((near_end(b.s, p.Ai) && !at_end(b.s, p.Ai)) || (near_end(b.t, p.Aj) && !at_end(b.t, p.Aj)))
    ambiguous = true;
  if (cand[1].r < b.r + 1e-9 && (at_end(cand[1].s, p.Ai) && at_end(cand[1].t, p.Aj)) !=
                                    (at_end(b.s, p.Ai) && at_end(b.t, p.Aj)))
    ambiguous = true;
  return at_end(b.s, p.Ai) && at_end(b.t, p.Aj) ? ContactType::TipToTip : ContactType::TipToSide;
}

TEST(ContactLaw, TypeFollowsTheSpecificationRule) {
  test::Rng rng(40);
  int counts[3] = {0, 0, 0}, ambiguous_count = 0, label_asymmetric = 0;
  for (int k = 0; k < 60000; ++k) {
    const SpinePair p = test::random_spine_pair(rng);
    if (p.Ai == 0 || p.Aj == 0) continue;  // type undefined for disks
    Contact c;
    if (evaluate_contact(p, 0.5, 0.7, c) != ContactStatus::Touching) continue;
    bool amb;
    const ContactType want = naive_type(p, 1.2, amb);
    if (amb) {
      ++ambiguous_count;
      continue;
    }
    ASSERT_EQ(c.type, want) << "k=" << k << " got " << to_string(c.type) << " want "
                            << to_string(want);
    ++counts[static_cast<int>(c.type)];
    Contact cs;
    evaluate_contact(swapped(p), 0.7, 0.5, cs);
    if (cs.type != c.type) ++label_asymmetric;
  }
  EXPECT_GT(counts[0], 1000);
  EXPECT_GT(counts[1], 1000);
  EXPECT_GT(counts[2], 1000);
  EXPECT_LT(ambiguous_count, 200);
  // The rule is applied from both spines, so the type never depends on the labels.
  EXPECT_EQ(label_asymmetric, 0);
}

}  // namespace
}  // namespace sphero
