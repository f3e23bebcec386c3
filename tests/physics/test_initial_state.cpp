// The starting configuration of a run (SPEC section 1, "Initial state"): random placement never
// crosses spines, is a deterministic function of the seed, has exactly the requested phi, and
// gives up with a clear error when phi is too high; the start-up relaxation reaches its target
// without crossing spines and is deterministic.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <string>
#include <vector>

#include "random_configs.hpp"
#include "same_bits.hpp"
#include "sphero/core/error.hpp"
#include "sphero/dynamics/initial_state.hpp"
#include "sphero/forces/contact.hpp"
#include "sphero/geometry/spine_geometry.hpp"

namespace sphero {
namespace {

using test::same_bits;
bool same_bits(const Configuration& a, const Configuration& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.ux, b.ux) &&
         same_bits(a.uy, b.uy) && same_bits(a.theta, b.theta) && same_bits(a.R, b.R) &&
         same_bits(a.A, b.A) && a.box.L == b.box.L && a.box.gamma == b.box.gamma;
}

struct PairScan {
  long long crossed = 0;        // by closest_points on the nearest image
  long long naive_crossed = 0;  // by the test support's independent orientation test
  long long touching = 0;
  double min_r_over_d = INFINITY;
};
// All pairs, brute force.
PairScan scan(const Configuration& c) {
  PairScan s;
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
      c.box.nearest_image(dx, dy);
      const SpinePair p{dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]};
      const ClosestPoints cp = closest_points(p);
      if (cp.crossed) ++s.crossed;
      if (test::naive_pair_crossed(c, i, j)) ++s.naive_crossed;
      Contact ct;
      if (evaluate_contact(p, c.R[i], c.R[j], ct) == ContactStatus::Touching) {
        ++s.touching;
        s.min_r_over_d = std::min(s.min_r_over_d, ct.r / ct.d);
      }
    }
  return s;
}

struct Dense {
  double alpha, phi;
};
const Dense kDense[] = {{4.0, 0.905}, {1.0, 0.88}, {0.01, 0.86}, {0.0, 0.86}};

TEST(RandomPlacement, NeverCrossesSpinesAndHasTheRequestedPhi) {
  for (const Dense d : kDense) {
    PlacementParams p;
    p.N = 256, p.alpha = d.alpha, p.phi = d.phi, p.seed = 17;
    const Configuration c = random_placement(p);
    ASSERT_EQ(c.size(), p.N);
    // phi = sum(Area) / L^2 with L = sqrt(sum(Area) / phi): exact up to the rounding of the
    // square root and the square (a few ulp).
    EXPECT_NEAR(c.packing_fraction(), d.phi, 4e-16 * d.phi);
    const PairScan s = scan(c);
    EXPECT_EQ(s.crossed, 0) << "alpha " << d.alpha;
    EXPECT_EQ(s.naive_crossed, 0) << "alpha " << d.alpha;
    EXPECT_GT(s.touching, 0);  // dense: overlaps are allowed, only crossings are not
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_GE(c.x[i], 0.0);
      EXPECT_LT(c.x[i], c.box.L);
      EXPECT_GE(c.y[i], -0.5 * c.box.L);
      EXPECT_LT(c.y[i], 0.5 * c.box.L);
      EXPECT_NEAR(c.ux[i], std::cos(c.theta[i]), 1e-15);
      EXPECT_NEAR(c.uy[i], std::sin(c.theta[i]), 1e-15);
      EXPECT_EQ(c.R[i], i < p.N / 2 ? 0.5 : 0.7);
      EXPECT_EQ(c.A[i], d.alpha * c.R[i]);
    }
  }
}

TEST(RandomPlacement, DeterministicForASeed) {
  PlacementParams p;
  p.N = 200, p.alpha = 1.0, p.phi = 0.85, p.seed = 99;
  const Configuration a = random_placement(p), b = random_placement(p);
  EXPECT_TRUE(same_bits(a, b));
  p.seed = 100;
  const Configuration c = random_placement(p);
  EXPECT_FALSE(same_bits(a.x, c.x));
}

TEST(RandomPlacement, GivesUpWithAClearErrorWhenTriesRunOut) {
  PlacementParams p;
  p.N = 512, p.alpha = 4.0, p.phi = 0.9, p.seed = 3;
  // At phi = 0.9 with rods of length 10 R many placements cross: 1.05 N tries cannot be enough.
  p.max_tries = 538;
  try {
    random_placement(p);
    FAIL() << "placement at phi 0.9 with " << p.max_tries << " tries did not fail";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("phi"), std::string::npos) << m;
    EXPECT_NE(m.find("0.9"), std::string::npos) << m;
    EXPECT_NE(m.find("538"), std::string::npos) << m;
  }
  p.max_tries = 1000000;  // the default succeeds
  EXPECT_NO_THROW(random_placement(p));
}

TEST(StartupRelaxation, ReachesTheTargetWithoutCrossingAndIsDeterministic) {
  for (const Dense d : kDense) {
    PlacementParams p;
    p.N = 256, p.alpha = d.alpha, p.phi = d.phi, p.seed = 21;
    const Configuration start = random_placement(p);
    const PairScan before = scan(start);
    ASSERT_LT(before.min_r_over_d, 0.5);  // the relaxation has work to do
    RelaxParams rp;                       // target r/d >= 0.5
    Configuration c = start;
    const RelaxReport rep = startup_relaxation(c, rp);
    EXPECT_TRUE(rep.reached) << "alpha " << d.alpha;
    EXPECT_GE(rep.min_r_over_d, rp.target_r_over_d);
    EXPECT_GT(rep.steps, 0);
    const PairScan after = scan(c);
    EXPECT_EQ(after.crossed, 0);
    EXPECT_EQ(after.naive_crossed, 0);
    // The report agrees with an independent brute-force scan over all pairs.
    EXPECT_GE(after.min_r_over_d, rp.target_r_over_d) << "alpha " << d.alpha;
    EXPECT_EQ(after.min_r_over_d, rep.min_r_over_d);
    EXPECT_EQ(c.box.L, start.box.L);
    EXPECT_EQ(c.box.gamma, 0.0);
    for (std::size_t i = 0; i < c.size(); ++i) {
      EXPECT_GE(c.x[i], 0.0);
      EXPECT_LT(c.x[i], c.box.L);
      EXPECT_GE(c.y[i], -0.5 * c.box.L);
      EXPECT_LT(c.y[i], 0.5 * c.box.L);
      EXPECT_NEAR(c.ux[i] * c.ux[i] + c.uy[i] * c.uy[i], 1.0, 1e-14);
    }
    std::cout << "alpha " << d.alpha << " phi " << d.phi << ": min r/d " << before.min_r_over_d
              << " -> " << rep.min_r_over_d << " in " << rep.steps << " steps, " << rep.halvings
              << " halvings\n";
    Configuration again = start;
    const RelaxReport rep2 = startup_relaxation(again, rp);
    EXPECT_TRUE(same_bits(c, again));
    EXPECT_EQ(rep.steps, rep2.steps);
  }
}

TEST(StartupRelaxation, DoesNotPressADeepPairThroughItself) {
  // Regression: at alpha = 4, phi = 0.905, N = 1024, seed 2, particles 661 and 781 start at
  // r = 0.14 (r/d = 0.1); under the contact law's finite barrier the relaxation (motion capped at a
  // quarter of the gap) let their other contacts press them together, r halving step after step
  // to ~1e-16, and it ended in touching spines (or "cannot avoid crossing spines").
  PlacementParams p;
  p.N = 1024, p.alpha = 4.0, p.phi = 0.905, p.seed = 2;
  Configuration c = random_placement(p);
  auto pair_r = [](const Configuration& q, std::size_t a, std::size_t b) {
    double dx = q.x[a] - q.x[b], dy = q.y[a] - q.y[b];
    q.box.nearest_image(dx, dy);
    return closest_points({dx, dy, q.ux[a], q.uy[a], q.ux[b], q.uy[b], q.A[a], q.A[b]}).r;
  };
  ASSERT_LT(pair_r(c, 661, 781), 0.2);
  const RelaxReport rep = startup_relaxation(c, RelaxParams{});
  std::cout << "seed 2: " << rep.steps << " steps, min r/d " << rep.min_r_over_d << ", pair r "
            << pair_r(c, 661, 781) << "\n";
  EXPECT_TRUE(rep.reached);
  EXPECT_GE(rep.min_r_over_d, 0.5);
  EXPECT_GE(pair_r(c, 661, 781), 0.5 * 1.4);
  const PairScan s = scan(c);
  EXPECT_EQ(s.crossed, 0);
  EXPECT_GE(s.min_r_over_d, 0.5);
}

TEST(StartupRelaxation, RefusesAConfigurationWithCrossedSpines) {
  Configuration c = make_bidisperse(32, 4.0, 0.3, 1.4);
  for (std::size_t i = 0; i < c.size(); ++i) {
    c.x[i] = (double(i % 4) + 0.5) * c.box.L / 4;
    c.y[i] = (double(i / 4) + 0.5) * c.box.L / 8 - 0.5 * c.box.L;
    c.set_angle(i, 0.0);
  }
  // Particles 5 and 6 crossed in an X at the same centre.
  c.x[6] = c.x[5], c.y[6] = c.y[5];
  c.set_angle(6, 1.0);
  try {
    startup_relaxation(c, RelaxParams{});
    FAIL() << "crossed spines were not refused";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("cross"), std::string::npos) << m;
    EXPECT_NE(m.find('5'), std::string::npos) << m;
    EXPECT_NE(m.find('6'), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace sphero
