#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "random_configs.hpp"
#include "sphero/core/error.hpp"
#include "sphero/geometry/shape.hpp"
#include "sphero/measure/contact_analysis.hpp"
#include "sphero/measure/contact_location.hpp"
#include "sphero/measure/contact_measurement.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

struct Body {
  double x, y, theta, R, A;
};

Configuration make_config(const std::vector<Body>& bodies, double L, double gamma = 0) {
  Configuration c;
  c.resize(bodies.size());
  c.box.L = L;
  c.box.gamma = gamma;
  for (std::size_t k = 0; k < bodies.size(); ++k) {
    c.x[k] = bodies[k].x;
    c.y[k] = bodies[k].y;
    c.R[k] = bodies[k].R;
    c.A[k] = bodies[k].A;
    c.set_angle(k, bodies[k].theta);
  }
  return c;
}

void all_pairs(std::size_t n, std::vector<std::int32_t>& first, std::vector<std::int32_t>& second) {
  first.clear();
  second.clear();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      first.push_back(std::int32_t(i)), second.push_back(std::int32_t(j));
}

ContactSample analyze(const Configuration& c, int side_weight = 2) {
  std::vector<std::int32_t> f, s;
  all_pairs(c.size(), f, s);
  return analyze_contacts(c, f, s, ContactAnalysisOptions{side_weight});
}

// The contact law of a record's pair (nearest image), recomputed: the slim record keeps only
// the type and the force magnitude of it, which must agree.
Contact law_of(const Configuration& c, const ContactRecord& r) {
  const std::size_t i = std::size_t(r.i), j = std::size_t(r.j);
  double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
  c.box.nearest_image(dx, dy);
  const SpinePair pair{dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]};
  Contact law;
  EXPECT_EQ(evaluate_contact(pair, c.R[i], c.R[j], law), ContactStatus::Touching);
  EXPECT_EQ(law.type, r.type);
  EXPECT_EQ(r.force, std::sqrt(law.fx * law.fx + law.fy * law.fy));
  return law;
}

// Distance of two angles modulo pi.
double mod_pi_distance(double a, double b) {
  return std::abs(std::remainder(a - b, kPi));
}

// Polar angle of a lab-frame offset (dx, dy) from a particle centre, in the frame of a spine at
// angle theta, folded into [0, pi): written out independently of the code under test.
double body_angle(double dx, double dy, double theta) {
  const double a = dx * std::cos(theta) + dy * std::sin(theta);
  const double b = -dx * std::sin(theta) + dy * std::cos(theta);
  double v = std::atan2(b, a);
  if (v < 0) v += kPi;
  return v >= kPi ? v - kPi : v;
}

TEST(ContactAnalysis, TipToTipPairHasEndForcePointsAndAnglesOnBothParticles) {
  // i horizontal at the origin (alpha = 2); j vertical, its lower end up and right of i's right
  // end: the closest points are both ends, n = -(1, 1)/sqrt 2.
  const Configuration c = make_config({{0, 0, 0, 0.5, 1.0}, {1.3, 1.7, 0.5 * kPi, 0.7, 1.4}}, 20);
  const ContactSample s = analyze(c);
  ASSERT_EQ(s.contacts.size(), 1u);
  const ContactRecord& r = s.contacts[0];
  const Contact law = law_of(c, r);
  EXPECT_EQ(r.type, ContactType::TipToTip);
  EXPECT_NEAR(law.s, 1.0, 1e-14);
  EXPECT_NEAR(law.t, -1.4, 1e-14);
  const double dist = 0.3 * std::sqrt(2.0), d = 1.2;
  EXPECT_NEAR(law.r, dist, 1e-14);
  EXPECT_NEAR(r.force, (1 / d) * (1 - dist / d), 1e-14);
  const double h = std::sqrt(0.5);
  EXPECT_NEAR(law.nx, -h, 1e-14);
  EXPECT_NEAR(law.ny, -h, 1e-14);
  // S_i = P_i - R_i n, S_j = P_j + R_j n.
  const double vi = body_angle(1.0 + 0.5 * h, 0.5 * h, 0);
  const double vj = body_angle(1.3 - 0.7 * h - 1.3, 0.3 - 0.7 * h - 1.7, 0.5 * kPi);
  EXPECT_NEAR(vi, std::atan2(0.5 * h, 1 + 0.5 * h), 1e-14);  // the hand value
  EXPECT_NEAR(r.at_i.vartheta(), vi, 1e-13);
  EXPECT_NEAR(r.at_j.vartheta(), vj, 1e-13);
  EXPECT_GT(r.at_j.vartheta(), 0.5 * kPi);  // upper half of j's left-hand cap: not folded to pi - v
  EXPECT_EQ(r.at_i.flat_side, 0);
  EXPECT_EQ(r.at_j.flat_side, 0);
  // Arc coordinates: cap angle pi/4 on i's right cap; 3 pi/4 on j's left cap, after the flat side.
  EXPECT_NEAR(r.at_i.arc, 0.25 * kPi, 1e-13);
  EXPECT_NEAR(r.at_j.arc, 0.75 * kPi + 2 * 2.0, 1e-13);
  EXPECT_NEAR(arc_from_angle(r.at_j.vartheta(), 2.0), r.at_j.arc, 1e-12);
  EXPECT_EQ(s.types_defined, true);
  EXPECT_DOUBLE_EQ(s.type_fraction(ContactType::TipToTip), 1.0);
  EXPECT_DOUBLE_EQ(s.z(), 1.0);
}

TEST(ContactAnalysis, AnglesAreInTheBodyFrameAndIndependentOfPairOrderAndRotation) {
  const std::vector<Body> base = {{0, 0, 0, 0.5, 1.0}, {1.3, 1.7, 0.5 * kPi, 0.7, 1.4}};
  const ContactSample ref = analyze(make_config(base, 20));
  for (const double rot : {0.4, 2.0, -2.9}) {
    std::vector<Body> b;
    for (const Body& p : base) {
      const double x = p.x * std::cos(rot) - p.y * std::sin(rot);
      const double y = p.x * std::sin(rot) + p.y * std::cos(rot);
      b.push_back({x, y, p.theta + rot, p.R, p.A});
    }
    std::reverse(b.begin(), b.end());  // also swaps the roles of i and j
    const ContactSample s = analyze(make_config(b, 20));
    ASSERT_EQ(s.contacts.size(), 1u);
    EXPECT_NEAR(mod_pi_distance(s.contacts[0].at_j.vartheta(), ref.contacts[0].at_i.vartheta()), 0,
                1e-12);
    EXPECT_NEAR(mod_pi_distance(s.contacts[0].at_i.vartheta(), ref.contacts[0].at_j.vartheta()), 0,
                1e-12);
    EXPECT_NEAR(s.contacts[0].at_i.arc, ref.contacts[0].at_j.arc, 1e-12);
  }
}

TEST(ContactAnalysis, TipToSidePairTouchesTheLowerFlatSideOfOneAndTheTipOfTheOther) {
  // j vertical below i, its upper end 0.8 below i's spine at x = 0.2.
  const Configuration c = make_config({{0, 0, 0, 0.5, 1.0}, {0.2, -1.8, 0.5 * kPi, 0.5, 1.0}}, 20);
  const ContactSample s = analyze(c);
  ASSERT_EQ(s.contacts.size(), 1u);
  const ContactRecord& r = s.contacts[0];
  const Contact law = law_of(c, r);
  EXPECT_EQ(r.type, ContactType::TipToSide);
  EXPECT_NEAR(law.s, 0.2, 1e-14);
  EXPECT_NEAR(law.t, 1.0, 1e-14);
  EXPECT_NEAR(law.nx, 0, 1e-14);
  EXPECT_NEAR(law.ny, 1, 1e-14);
  // S_i = (0.2, -0.5): lower flat side, vartheta = atan2(-0.5, 0.2) + pi.
  EXPECT_NEAR(r.at_i.vartheta(), std::atan2(-0.5, 0.2) + kPi, 1e-13);
  EXPECT_EQ(r.at_i.flat_side, -1);
  // Folded: the lower side at x maps to the upper at -x: lambda = pi/2 + alpha + x/R.
  EXPECT_NEAR(r.at_i.arc, 0.5 * kPi + 2 + 0.4, 1e-13);
  EXPECT_NEAR(angle_from_arc(r.at_i.arc, 2.0), r.at_i.vartheta(), 1e-13);
  // S_j is j's upper tip: vartheta = 0 (mod pi).
  EXPECT_NEAR(mod_pi_distance(r.at_j.vartheta(), 0), 0, 1e-13);
  EXPECT_EQ(r.at_j.flat_side, 0);
  EXPECT_DOUBLE_EQ(s.type_fraction(ContactType::TipToSide), 1.0);
}

TEST(ContactAnalysis, ParallelSideToSideUsesTheMidpointSpreadsOverTheOverlapAndCountsTwice) {
  // Spines overlap on [-0.4, 1] of i and [-1, 0.4] of j, 0.8 apart.
  const Configuration c = make_config({{0, 0, 0, 0.5, 1.0}, {0.6, 0.8, 0, 0.5, 1.0}}, 20);
  const ContactSample s = analyze(c);
  ASSERT_EQ(s.contacts.size(), 1u);
  const ContactRecord& r = s.contacts[0];
  const Contact law = law_of(c, r);
  EXPECT_EQ(r.type, ContactType::SideToSide);
  EXPECT_TRUE(law.parallel_midpoint);
  EXPECT_NEAR(law.s, 0.3, 1e-14);  // middle of the overlap on each spine
  EXPECT_NEAR(law.t, -0.3, 1e-14);
  EXPECT_EQ(r.at_i.flat_side, +1);  // j is above i
  EXPECT_EQ(r.at_j.flat_side, -1);
  EXPECT_NEAR(r.at_i.vartheta(), std::atan2(0.5, 0.3), 1e-13);
  EXPECT_NEAR(r.at_j.vartheta(), std::atan2(0.5, 0.3), 1e-13);  // (-0.3, -0.5) folded
  // Stretch on the flat side: lambda = pi/2 + alpha - x/R over x in [-0.4, 1] (upper side of i),
  // and pi/2 + alpha + x/R over x in [-1, 0.4] (lower side of j): both [pi/2, pi/2 + 2.8].
  EXPECT_NEAR(r.at_i.arc_lo, 0.5 * kPi, 1e-13);
  EXPECT_NEAR(r.at_i.arc_hi, 0.5 * kPi + 2.8, 1e-13);
  EXPECT_NEAR(r.at_j.arc_lo, 0.5 * kPi, 1e-13);
  EXPECT_NEAR(r.at_j.arc_hi, 0.5 * kPi + 2.8, 1e-13);
  EXPECT_DOUBLE_EQ(s.z(), 2.0);  // one contact, counted twice, over two particles
  EXPECT_DOUBLE_EQ(s.type_fraction(ContactType::SideToSide), 1.0);
  EXPECT_DOUBLE_EQ(s.type_fraction(ContactType::TipToSide), 0.0);

  // The location histogram gets the weight of each particle spread over exactly the overlap:
  // 10 flat bins of arc 0.4 (units of R), of which the first 7 are covered.
  ContactMeasurementOptions o;
  o.cap_bins = 5;
  o.flat_bins = 10;
  ContactMeasurement m(2.0, o);
  std::vector<std::int32_t> f, sec;
  all_pairs(2, f, sec);
  m.observe(c, f, sec, 0);
  const LocationResult res = m.location().result();
  const LocationBins& bins = m.location().bins();
  const double H = bins.half_perimeter();
  EXPECT_DOUBLE_EQ(res.weight, 2.0);
  for (std::size_t k = 0; k < bins.size(); ++k) {
    const bool covered = k >= 5 && k < 12;
    EXPECT_NEAR(res.P[k], covered ? (1.0 / 7.0) * H / 0.4 : 0.0, 1e-12) << "bin " << k;
  }
  EXPECT_NEAR(res.P_side, 1.0, 1e-15);
  const std::vector<std::string>& names = ContactMeasurement::series_names();
  const auto value = [&](const std::string& n) {
    return m.series_values()[std::size_t(std::find(names.begin(), names.end(), n) - names.begin())];
  };
  EXPECT_DOUBLE_EQ(value("z"), 2.0);
  EXPECT_DOUBLE_EQ(value("frac_side_side"), 1.0);
  EXPECT_DOUBLE_EQ(value("p_side"), 1.0);
  EXPECT_DOUBLE_EQ(value("loc_weight"), 2.0);
  EXPECT_DOUBLE_EQ(value("contacts"), 1.0);
}

TEST(ContactAnalysis, TiltedSideToSideActsAtAnEndButLiesOnTheFacingFlatSides) {
  const double tilt = 0.05;
  const Configuration c = make_config({{0, 0, 0, 0.5, 1.0}, {0.6, 0.8, tilt, 0.5, 1.0}}, 20);
  const ContactSample s = analyze(c);
  ASSERT_EQ(s.contacts.size(), 1u);
  const ContactRecord& r = s.contacts[0];
  const Contact law = law_of(c, r);
  EXPECT_EQ(r.type, ContactType::SideToSide);
  EXPECT_FALSE(law.parallel_midpoint);
  EXPECT_NEAR(law.t, -1.0, 1e-14);  // j's left end is the closer stretch end
  EXPECT_EQ(r.at_i.flat_side, +1);
  EXPECT_EQ(r.at_j.flat_side, -1);
  // vartheta of the real surface point S_j = P_j + R n, on j's cap next to its flat side.
  const double pjx = 0.6 - std::cos(tilt), pjy = 0.8 - std::sin(tilt);
  const double vj = body_angle(pjx + 0.5 * law.nx - 0.6, pjy + 0.5 * law.ny - 0.8, tilt);
  EXPECT_NEAR(r.at_j.vartheta(), vj, 1e-13);
  EXPECT_NEAR(angle_from_arc(r.at_j.arc, 2.0), r.at_j.vartheta(), 1e-12);
  // The stretch on i: x in [0.6 - cos(tilt), 1].
  EXPECT_NEAR(r.at_i.arc_lo, 0.5 * kPi + 2 - 1.0 / 0.5, 1e-13);
  EXPECT_NEAR(r.at_i.arc_hi, 0.5 * kPi + 2 - (0.6 - std::cos(tilt)) / 0.5, 1e-13);
}

TEST(ContactAnalysis, ContactAcrossTheLeesEdwardsBoundaryMatchesTheSamePairInTheBulk) {
  const double L = 10, gamma = 0.3;
  // Bulk: j above i. Across: j moved one box down, so its image one box up (shifted by gamma L)
  // is where the bulk j is.
  const Configuration bulk =
      make_config({{5, 4.6, 0.1, 0.5, 1.0}, {5.4, 6.2, 1.2, 0.7, 1.4}}, L, gamma);
  Configuration across = bulk;
  across.y[1] -= L;
  across.x[1] -= gamma * L;
  across.wrap_all();
  const ContactSample a = analyze(bulk), b = analyze(across);
  ASSERT_EQ(a.contacts.size(), 1u);
  ASSERT_EQ(b.contacts.size(), 1u);
  EXPECT_EQ(a.contacts[0].type, b.contacts[0].type);
  EXPECT_NEAR(a.contacts[0].force, b.contacts[0].force, 1e-12);
  EXPECT_NEAR(a.contacts[0].at_i.vartheta(), b.contacts[0].at_i.vartheta(), 1e-12);
  EXPECT_NEAR(a.contacts[0].at_j.vartheta(), b.contacts[0].at_j.vartheta(), 1e-12);
}

TEST(ContactAnalysis, CrossedSpinesAreAnError) {
  const Configuration c = make_config({{0, 0, 0, 0.5, 1.0}, {0.1, 0.1, 0.5 * kPi, 0.5, 1.0}}, 20);
  EXPECT_THROW(analyze(c), Error);
}

// Seven disks in a hexagonal patch (the centre has 6 contacts, each ring disk 3), a disk B touching
// two ring disks, and a disk A touching only B. Round 1 removes A; only then does B have fewer
// than three contacts, so round 2 removes it.
std::vector<Body> hexagon_with_tail() {
  const double rho = 0.95;
  std::vector<Body> b = {{10, 10, 0.3, 0.5, 0}};
  for (int k = 0; k < 6; ++k)
    b.push_back(
        {10 + rho * std::cos(k * kPi / 3), 10 + rho * std::sin(k * kPi / 3), 0.1 * k, 0.5, 0});
  const double rb = 2 * rho * std::cos(kPi / 6), ra = rb + rho;
  b.push_back({10 + rb * std::cos(kPi / 6), 10 + rb * std::sin(kPi / 6), 0, 0.5, 0});  // B
  b.push_back({10 + ra * std::cos(kPi / 6), 10 + ra * std::sin(kPi / 6), 0, 0.5, 0});  // A
  return b;
}

TEST(ContactAnalysis, RattlerRemovalTakesTwoRoundsForAChainOfDependence) {
  const ContactSample s = analyze(make_config(hexagon_with_tail(), 20));
  ASSERT_EQ(s.contacts.size(), 15u);  // 6 spokes, 6 ring, B-ring twice, A-B
  EXPECT_FALSE(s.types_defined);      // disks
  EXPECT_EQ(s.rounds, 2);
  EXPECT_EQ(s.num_rattlers, 2u);
  EXPECT_EQ(s.removal_round[8], 1);  // A
  EXPECT_EQ(s.removal_round[7], 2);  // B
  for (std::size_t p = 0; p < 7; ++p) EXPECT_EQ(s.rattler[p], 0) << p;
  EXPECT_NEAR(s.z(), 2.0 * 15 / 9, 1e-14);
  EXPECT_NEAR(s.z_without_rattlers(), 2.0 * 12 / 7, 1e-14);
  EXPECT_NEAR(s.rattler_fraction(), 2.0 / 9, 1e-15);
  EXPECT_TRUE(std::isnan(s.type_fraction(ContactType::TipToTip)));
}

TEST(ContactAnalysis, RattlersDoNotDependOnParticleOrder) {
  std::vector<Body> b = hexagon_with_tail();
  const ContactSample ref = analyze(make_config(b, 20));
  std::vector<std::size_t> perm(b.size());
  for (std::size_t k = 0; k < perm.size(); ++k) perm[k] = k;
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 5; ++trial) {
    std::shuffle(perm.begin(), perm.end(), rng);
    std::vector<Body> pb;
    for (const std::size_t k : perm) pb.push_back(b[k]);
    const ContactSample s = analyze(make_config(pb, 20));
    for (std::size_t k = 0; k < perm.size(); ++k) EXPECT_EQ(s.rattler[k], ref.rattler[perm[k]]);
    EXPECT_EQ(s.rounds, ref.rounds);
  }
}

// The rule of contact_analysis.hpp applied literally: every round recounts each remaining
// particle's contacts among the remaining ones from scratch.
struct RattlerRounds {
  std::vector<int> round;  // 0: kept
  int rounds = 0;
  double kept_weight = 0;
};
RattlerRounds rattlers_by_recounting(const ContactSample& s, int side_weight) {
  const std::size_t n = s.num_particles;
  RattlerRounds out;
  out.round.assign(n, 0);
  for (int r = 1;; ++r) {
    std::vector<int> count(n, 0), upper(n, 0), lower(n, 0);
    for (const ContactRecord& c : s.contacts) {
      if (out.round[std::size_t(c.i)] != 0 || out.round[std::size_t(c.j)] != 0) continue;
      const int w = c.type == ContactType::SideToSide ? side_weight : 1;
      for (const auto& [p, e] : {std::pair{c.i, c.at_i}, std::pair{c.j, c.at_j}}) {
        count[std::size_t(p)] += w;
        upper[std::size_t(p)] += e.flat_side > 0;
        lower[std::size_t(p)] += e.flat_side < 0;
      }
    }
    std::vector<std::size_t> going;
    for (std::size_t p = 0; p < n; ++p)
      if (out.round[p] == 0 && count[p] < 3 && !(upper[p] > 0 && lower[p] > 0)) going.push_back(p);
    if (going.empty()) break;
    for (const std::size_t p : going) out.round[p] = r;
    out.rounds = r;
  }
  for (const ContactRecord& c : s.contacts)
    if (out.round[std::size_t(c.i)] == 0 && out.round[std::size_t(c.j)] == 0)
      out.kept_weight += c.z_weight();
  return out;
}

// Random contact networks, from loose ones (long cascades) to dense ones (no rattler at all),
// against the recount: labels, rounds, counts and Z without rattlers.
TEST(ContactAnalysis, RattlerRoundsMatchARecountFromScratchOnRandomNetworks) {
  std::mt19937_64 rng(2024);
  int longest = 0, without = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const std::size_t n = 40 + std::size_t(rng() % 200);
    const double degree = 1.0 + 0.15 * (trial % 40);  // contacts per particle
    ContactSample s;
    s.num_particles = n;
    std::uniform_int_distribution<int> pick(0, int(n) - 1), side(-1, 1), type(0, 2);
    if (trial % 10 == 9) {  // a ring to the next two: at least 4 contacts each, no rattler
      for (std::size_t p = 0; p < n; ++p)
        for (const std::size_t d : {1, 2}) {
          ContactRecord c;
          c.i = int(p), c.j = int((p + d) % n);
          s.contacts.push_back(c);
        }
    }
    for (std::size_t k = 0; k < std::size_t(degree * double(n) / 2); ++k) {
      ContactRecord c;
      c.i = pick(rng);
      do c.j = pick(rng);
      while (c.j == c.i);
      c.type = ContactType(type(rng));
      c.at_i.flat_side = side(rng), c.at_j.flat_side = side(rng);
      s.contacts.push_back(c);
    }
    for (const int side_weight : {1, 2}) {
      find_rattlers(s, side_weight);
      const RattlerRounds ref = rattlers_by_recounting(s, side_weight);
      std::size_t rattlers = 0;
      for (std::size_t p = 0; p < n; ++p) {
        EXPECT_EQ(s.removal_round[p], ref.round[p]) << trial << " particle " << p;
        EXPECT_EQ(s.rattler[p], ref.round[p] != 0 ? 1 : 0);
        rattlers += ref.round[p] != 0;
      }
      EXPECT_EQ(s.rounds, ref.rounds) << trial;
      EXPECT_EQ(s.num_rattlers, rattlers);
      EXPECT_EQ(s.weighted_contacts_kept, ref.kept_weight);
      longest = std::max(longest, ref.rounds);
      without += ref.rounds == 0;
    }
  }
  EXPECT_GE(longest, 5);  // the networks reach long cascades
  EXPECT_GE(without, 4);  // and ones with no rattler
}

// A periodic column of M horizontal rods, each overlapping the ones above and below side to side.
std::vector<Body> rod_column(int M, double h, double L) {
  std::vector<Body> b;
  for (int k = 0; k < M; ++k) b.push_back({0.5 * L, -0.5 * L + (k + 0.5) * h, 0, 0.5, 1.0});
  return b;
}

TEST(ContactAnalysis, ContactsOnBothFlatSidesKeepAParticleWithTwoContacts) {
  const int M = 8;
  const double h = 0.9, L = M * h;
  const Configuration c = make_config(rod_column(M, h, L), L);
  // Side-to-side counted once: every rod has 2 contacts, one on each flat side: not a rattler.
  const ContactSample once = analyze(c, 1);
  ASSERT_EQ(once.contacts.size(), std::size_t(M));
  for (const ContactRecord& r : once.contacts) {
    EXPECT_EQ(r.type, ContactType::SideToSide);
    EXPECT_EQ(r.at_i.flat_side * r.at_j.flat_side, -1);  // opposite sides of the two rods
  }
  EXPECT_EQ(once.num_rattlers, 0u);
  EXPECT_DOUBLE_EQ(once.z(), 4.0);
  EXPECT_EQ(analyze(c, 2).num_rattlers, 0u);

  // Break the ring: the chain unravels from its ends, one rod per end and round.
  std::vector<Body> open = rod_column(M, h, L);
  open.erase(open.begin());
  const ContactSample chain = analyze(make_config(open, L), 1);
  EXPECT_EQ(chain.num_rattlers, std::size_t(M - 1));
  EXPECT_EQ(chain.rounds, 4);
  EXPECT_EQ(chain.removal_round[0], 1);
  EXPECT_EQ(chain.removal_round[3], 4);
  EXPECT_TRUE(std::isnan(chain.z_without_rattlers()));
}

TEST(ContactAnalysis, FlatSideExceptionAppliesToTipToSideContactsOnOppositeSides) {
  // i horizontal; j touches its upper flat side with a tip, k its lower flat side.
  const Configuration both = make_config(
      {{0, 0, 0, 0.5, 1.0}, {0.2, 1.8, 0.5 * kPi, 0.5, 1.0}, {-0.3, -1.8, 0.5 * kPi, 0.5, 1.0}},
      20);
  const ContactSample s = analyze(both);
  ASSERT_EQ(s.contacts.size(), 2u);
  EXPECT_EQ(s.removal_round[1], 1);
  EXPECT_EQ(s.removal_round[2], 1);
  EXPECT_EQ(s.removal_round[0], 2);  // not in round 1: contacts on both flat sides
  // Control: both on the upper side, i goes in round 1.
  const Configuration same = make_config(
      {{0, 0, 0, 0.5, 1.0}, {0.2, 1.8, 0.5 * kPi, 0.5, 1.0}, {-0.9, 1.8, 0.5 * kPi, 0.5, 1.0}}, 20);
  const ContactSample t = analyze(same);
  ASSERT_EQ(t.contacts.size(), 2u);
  EXPECT_EQ(t.removal_round[0], 1);
}

TEST(ContactAnalysis, NeighbourListGivesTheSameContactsAsAllPairs) {
  test::Rng rng(11);
  const Configuration c = test::random_configuration(200, 1.0, 0.6, rng);
  NeighborList nl(0.3);
  nl.build(c, 0.0);
  const ContactSample a = analyze_contacts(c, nl), b = analyze(c);
  EXPECT_GT(a.contacts.size(), 100u);
  EXPECT_EQ(a.contacts.size(), b.contacts.size());
  EXPECT_EQ(a.by_type, b.by_type);
  EXPECT_EQ(a.num_rattlers, b.num_rattlers);
  EXPECT_DOUBLE_EQ(a.z(), b.z());
  for (const ContactSample* s : {&a, &b})
    for (const ContactRecord& r : s->contacts)
      for (const ContactEnd* e : {&r.at_i, &r.at_j})
        EXPECT_NEAR(mod_pi_distance(angle_from_arc(e->arc, 1.0), e->vartheta()), 0, 1e-9);
}

// --- The blocked path against the scalar contact law -------------------------------------------

// The records of the scalar path: evaluate_contact and contact_end pair by pair, in pair order.
std::vector<ContactRecord> scalar_records(const Configuration& c,
                                          const std::vector<std::int32_t>& first,
                                          const std::vector<std::int32_t>& second,
                                          std::size_t& wide) {
  std::vector<ContactRecord> out;
  wide = 0;
  for (std::size_t k = 0; k < first.size(); ++k) {
    const std::size_t i = std::size_t(first[k]), j = std::size_t(second[k]);
    double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
    c.box.nearest_image(dx, dy);
    Contact law;
    if (evaluate_contact({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}, c.R[i],
                         c.R[j], law) != ContactStatus::Touching)
      continue;
    ContactRecord r;
    r.i = first[k];
    r.j = second[k];
    r.type = law.type;
    r.force = std::sqrt(law.fx * law.fx + law.fy * law.fy);
    const bool ss = law.type == ContactType::SideToSide;
    r.at_i = contact_end(law.s, -c.R[i] * law.nx, -c.R[i] * law.ny, c.ux[i], c.uy[i], c.R[i],
                         c.A[i], ss, law.on_flat_i, law.on_i);
    r.at_j = contact_end(law.t, c.R[j] * law.nx, c.R[j] * law.ny, c.ux[j], c.uy[j], c.R[j], c.A[j],
                         ss, law.on_flat_j, law.on_j);
    if (ss && law.d - law.r > 2 * std::min(c.A[i], c.A[j])) ++wide;
    out.push_back(r);
  }
  return out;
}

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

void expect_same_end(const ContactEnd& a, const ContactEnd& b, std::size_t k) {
  EXPECT_TRUE(same_bits(a.arc, b.arc)) << "record " << k << ": arc " << a.arc << " " << b.arc;
  EXPECT_TRUE(same_bits(a.arc_lo, b.arc_lo)) << "record " << k;
  EXPECT_TRUE(same_bits(a.arc_hi, b.arc_hi)) << "record " << k;
  EXPECT_TRUE(same_bits(a.sa, b.sa)) << "record " << k;
  EXPECT_TRUE(same_bits(a.sb, b.sb)) << "record " << k;
  EXPECT_EQ(a.flat_side, b.flat_side) << "record " << k;
}

// Pairs (2k, 2k+1) of random spine pairs of every geometry (generic, nearly parallel, end to end,
// near-crossing, disks, exactly parallel) at random places of a sheared box, so that many lie
// across its boundaries; crossed pairs left out (they are an error of their own).
Configuration random_pair_configuration(test::Rng& rng, std::size_t pairs,
                                        std::vector<std::int32_t>& first,
                                        std::vector<std::int32_t>& second) {
  Configuration c;
  c.resize(2 * pairs);
  c.box.L = 30;
  c.box.gamma = rng.gamma();
  first.clear();
  second.clear();
  for (std::size_t k = 0; k < pairs; ++k) {
    SpinePair p = test::random_spine_pair(rng);
    const double kind = rng.uniform();
    const bool grid = kind >= 0.10 && kind < 0.25;
    if (kind < 0.05) {  // exactly parallel: the midpoint rule
      p.ujx = p.uix, p.ujy = p.uiy;
    } else if (kind < 0.10) {  // parallel to 1e-6 .. 1e-12, on both sides of the midpoint rule
      test::make_nearly_parallel(rng, p);
    } else if (kind < 0.25) {  // axis-aligned spines on a grid: ties, zeros, points on an axis
      p = test::axis_grid_pair(rng);
    }
    const std::size_t i = 2 * k, j = 2 * k + 1;
    c.x[j] = rng.uniform(0, c.box.L), c.y[j] = rng.uniform(-0.5, 0.5) * c.box.L;
    if (grid)  // exact differences, away from the boundaries
      c.x[j] = 10 + 0.25 * double(rng.index(40)), c.y[j] = -5 + 0.25 * double(rng.index(40));
    c.x[i] = c.x[j] + p.dx, c.y[i] = c.y[j] + p.dy;
    c.box.wrap(c.x[i], c.y[i]);
    c.ux[i] = p.uix, c.uy[i] = p.uiy, c.ux[j] = p.ujx, c.uy[j] = p.ujy;
    c.A[i] = p.Ai, c.A[j] = p.Aj;
    c.R[i] = rng.chance(0.5) ? 0.5 : 0.7, c.R[j] = rng.chance(0.5) ? 0.5 : 0.7;
    double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
    c.box.nearest_image(dx, dy);
    Contact law;
    if (evaluate_contact({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}, c.R[i],
                         c.R[j], law) == ContactStatus::Crossed)
      continue;
    first.push_back(std::int32_t(i));
    second.push_back(std::int32_t(j));
  }
  return c;
}

TEST(ContactAnalysis, BlockedPathGivesTheBitsOfTheScalarContactLawForEveryGeometry) {
  test::Rng rng(2027);
  std::size_t records = 0, side = 0, parallel = 0;
  for (int rep = 0; rep < 4; ++rep) {
    std::vector<std::int32_t> first, second;
    const Configuration c = random_pair_configuration(rng, 5003, first, second);
    std::size_t wide = 0;
    const std::vector<ContactRecord> want = scalar_records(c, first, second, wide);
    const ContactSample got = analyze_contacts(c, first, second);
    ASSERT_EQ(got.contacts.size(), want.size());
    EXPECT_EQ(got.wide_side_to_side, wide);
    std::array<std::size_t, 3> by_type{};
    for (std::size_t k = 0; k < want.size(); ++k) {
      const ContactRecord &a = got.contacts[k], &b = want[k];
      ASSERT_EQ(a.i, b.i) << "record " << k;
      ASSERT_EQ(a.j, b.j) << "record " << k;
      EXPECT_EQ(a.type, b.type) << "record " << k;
      EXPECT_TRUE(same_bits(a.force, b.force)) << "record " << k;
      expect_same_end(a.at_i, b.at_i, k);
      expect_same_end(a.at_j, b.at_j, k);
      ++by_type[std::size_t(b.type)];
      side += b.type == ContactType::SideToSide;
      const std::size_t i = std::size_t(b.i), j = std::size_t(b.j);
      parallel += b.type == ContactType::SideToSide && c.ux[i] == c.ux[j] && c.uy[i] == c.uy[j];
    }
    EXPECT_EQ(got.by_type, by_type);
    records += want.size();
  }
  // Every branch was taken: many contacts, of every kind, the midpoint rule among them.
  EXPECT_GT(records, 4000u);
  EXPECT_GT(side, 500u);
  EXPECT_GT(parallel, 50u);
}

TEST(ContactAnalysis, TheFirstCrossedPairInPairOrderIsNamed) {
  // Pairs (0,1), (2,3), ... in a block of 16 and beyond; pairs 5 and 21 cross.
  std::vector<Body> b;
  for (int k = 0; k < 24; ++k) {
    const double x = 3.0 * k + 1, crossed = (k == 5 || k == 21) ? 0.5 * kPi : 0.0;
    b.push_back({x, 5, 0, 0.5, 1.0});
    b.push_back({x + 0.1, 5.1, crossed, 0.5, 1.0});
  }
  const Configuration c = make_config(b, 80);
  std::vector<std::int32_t> f, s;
  for (int k = 0; k < 24; ++k) f.push_back(2 * k), s.push_back(2 * k + 1);
  const std::string what = test::error_of([&] { analyze_contacts(c, f, s); });
  EXPECT_NE(what.find("particles 10 and 11 cross"), std::string::npos) << what;
  // Alone in its block the second crossing is named the same way.
  f.erase(f.begin() + 5), s.erase(s.begin() + 5);
  const std::string second = test::error_of([&] { analyze_contacts(c, f, s); });
  EXPECT_NE(second.find("particles 42 and 43 cross"), std::string::npos) << second;
}

// --- ContactMeasurement: state and checkpoints -------------------------------------------------

// Bitwise equality of two maps, NaN equal to NaN.
void expect_same(const ArrayMap& a, const ArrayMap& b) {
  ASSERT_EQ(a.size(), b.size());
  for (auto ia = a.begin(), ib = b.begin(); ia != a.end(); ++ia, ++ib) {
    ASSERT_EQ(ia->first, ib->first);
    ASSERT_EQ(ia->second.size(), ib->second.size()) << ia->first;
    for (std::size_t k = 0; k < ia->second.size(); ++k) {
      const double x = ia->second[k], y = ib->second[k];
      EXPECT_TRUE((std::isnan(x) && std::isnan(y)) || x == y) << ia->first << "[" << k << "]";
    }
  }
}

TEST(ContactMeasurement, SaveLoadRoundTripIsExactAndContinuesBitForBit) {
  test::Rng rng(5);
  std::vector<Configuration> samples;
  for (int k = 0; k < 9; ++k) samples.push_back(test::random_configuration(120, 1.0, 0.55, rng));
  ContactMeasurementOptions o;
  o.block_samples = 3;
  o.cap_bins = 12;
  o.flat_bins = 8;
  o.theta_bins = 18;
  const auto observe = [&](ContactMeasurement& m, int k) {
    std::vector<std::int32_t> f, s;
    all_pairs(samples[std::size_t(k)].size(), f, s);
    m.observe(samples[std::size_t(k)], f, s, k);
  };
  ContactMeasurement straight(1.0, o);
  for (int k = 0; k < 5; ++k) observe(straight, k);
  ArrayMap saved;
  straight.save(saved);
  ContactMeasurement resumed(1.0, o);
  resumed.load(saved);
  ArrayMap again;
  resumed.save(again);
  expect_same(saved, again);
  for (int k = 5; k < 9; ++k) {
    observe(straight, k);
    observe(resumed, k);
    ASSERT_EQ(straight.series_values().size(), ContactMeasurement::series_names().size());
    for (std::size_t q = 0; q < straight.series_values().size(); ++q) {
      const double x = straight.series_values()[q], y = resumed.series_values()[q];
      EXPECT_TRUE((std::isnan(x) && std::isnan(y)) || x == y) << q;
    }
  }
  ArrayMap s1, s2, r1, r2;
  straight.save(s1);
  resumed.save(s2);
  expect_same(s1, s2);
  straight.results(r1);
  resumed.results(r2);
  expect_same(r1, r2);
  EXPECT_EQ(straight.location().result().blocks, 3u);  // samples 0-2, 3-5, 6-8
  EXPECT_GT(straight.location().result().weight, 0.0);
  EXPECT_FALSE(std::isnan(straight.location().result().P_error[0]));

  // Other options are refused, and so is a sample number that does not increase.
  ContactMeasurementOptions other = o;
  other.flat_bins = 9;
  ContactMeasurement wrong(1.0, other);
  EXPECT_THROW(wrong.load(saved), Error);
  ContactMeasurement wrong_alpha(2.0, o);
  EXPECT_THROW(wrong_alpha.load(saved), Error);
  std::vector<std::int32_t> f, s;
  all_pairs(samples[0].size(), f, s);
  EXPECT_THROW(resumed.observe(samples[0], f, s, 8), Error);
}

TEST(ContactMeasurement, RefusesBadOptionsAndAConfigurationOfAnotherAlpha) {
  ContactMeasurementOptions o;
  o.side_weight = 3;
  EXPECT_THROW(ContactMeasurement(1.0, o), Error);
  o = ContactMeasurementOptions{};
  o.block_samples = 0;
  EXPECT_THROW(ContactMeasurement(1.0, o), Error);
  ContactMeasurement m(1.0);
  const Configuration c = make_config({{0, 0, 0, 0.5, 1.0}}, 20);
  EXPECT_THROW(m.observe(c, {}, {}, 0), Error);
}

TEST(ContactMeasurement, DiskSystemReportsUndefinedLocationsAsNaNButKeepsCounts) {
  const Configuration c = make_config(hexagon_with_tail(), 20);
  ContactMeasurement m(0.0);
  std::vector<std::int32_t> f, s;
  all_pairs(c.size(), f, s);
  m.observe(c, f, s, 0);
  const std::vector<std::string>& names = ContactMeasurement::series_names();
  const auto value = [&](const std::string& n) {
    return m.series_values()[std::size_t(std::find(names.begin(), names.end(), n) - names.begin())];
  };
  EXPECT_DOUBLE_EQ(value("contacts"), 15);
  EXPECT_DOUBLE_EQ(value("loc_weight"), 30);
  EXPECT_NEAR(value("z"), 30.0 / 9, 1e-14);
  EXPECT_NEAR(value("z_no_rattlers"), 24.0 / 7, 1e-14);
  EXPECT_TRUE(std::isnan(value("p_side")));
  EXPECT_TRUE(std::isnan(value("loc_cos2")));
  EXPECT_TRUE(std::isnan(value("frac_side_side")));
  const LocationResult r = m.location().result();
  EXPECT_DOUBLE_EQ(r.weight, 30);
  EXPECT_DOUBLE_EQ(r.points, 30);
  for (const double p : r.P) EXPECT_TRUE(std::isnan(p));
  for (const double cm : r.C) EXPECT_TRUE(std::isnan(cm));
  EXPECT_TRUE(std::isnan(r.P_side));
  // Without rattlers: the 12 contacts of the hexagon, seen from both particles.
  EXPECT_DOUBLE_EQ(m.location_without_rattlers().result().weight, 24);
}

}  // namespace
}  // namespace sphero
