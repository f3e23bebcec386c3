// Forces over pair lists: the fast (vectorised) kernel against the reference kernel on random dense
// configurations (the same pair law in pair order: the same bits), crossing detection, momentum and
// angular-momentum balance, the virial against the contact arms, invariance under shifts,
// Lees-Edwards images and gamma -> gamma +- 1, and the near-parallel pairs that the fast kernel
// hands to the contact law.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "random_configs.hpp"
#include "sphero/core/error.hpp"
#include "sphero/forces/contact.hpp"
#include "sphero/forces/force_field.hpp"
#include "sphero/forces/pair_lanes.hpp"
#include "sphero/geometry/particle_order.hpp"
#include "sphero/geometry/spine_geometry.hpp"

namespace sphero {
namespace {

using Pairs = std::vector<std::int32_t>;

ForceResult forces(const Configuration& c, const Pairs& a, const Pairs& b, KernelKind k,
                   Extras e = Extras::Gaps) {
  ForceResult r;
  compute_forces(c, a, b, k, e, r);
  return r;
}

double max_abs(const std::vector<double>& v) {
  double m = 0;
  for (const double x : v) m = std::max(m, std::abs(x));
  return m;
}

// Two results agree to `tol` relative to the largest force, torque, |energy| and |W| component.
// Forces and torques are compared per particle against the largest one in the system (a particle's
// sum can cancel to ~0, so its own size is no scale); the torque scale is at least the largest
// force times the largest reach (disks have torques of pure rounding, ~1e-17).
void expect_agree(const ForceResult& a, const ForceResult& b, double tol, const char* what,
                  double reach = 1.0) {
  ASSERT_EQ(a.fx.size(), b.fx.size());
  const double fs = std::max(max_abs(a.fx), max_abs(a.fy));
  const double ts = std::max(max_abs(a.tau), fs * reach);
  for (std::size_t i = 0; i < a.fx.size(); ++i) {
    ASSERT_NEAR(a.fx[i], b.fx[i], tol * fs) << what << " particle " << i;
    ASSERT_NEAR(a.fy[i], b.fy[i], tol * fs) << what << " particle " << i;
    ASSERT_NEAR(a.tau[i], b.tau[i], tol * ts) << what << " particle " << i;
  }
  EXPECT_NEAR(a.energy, b.energy, tol * std::abs(a.energy)) << what;
  const double ws = std::max({std::abs(a.wxx), std::abs(a.wyy), std::abs(a.wxy), std::abs(a.wyx)});
  EXPECT_NEAR(a.wxx, b.wxx, tol * ws) << what;
  EXPECT_NEAR(a.wxy, b.wxy, tol * ws) << what;
  EXPECT_NEAR(a.wyx, b.wyx, tol * ws) << what;
  EXPECT_NEAR(a.wyy, b.wyy, tol * ws) << what;
  EXPECT_EQ(a.contacts, b.contacts) << what;
  EXPECT_EQ(a.deep_contacts, b.deep_contacts) << what;
  EXPECT_NEAR(a.min_r_over_d, b.min_r_over_d, 1e-12) << what;
  EXPECT_EQ(a.crossed_i, b.crossed_i) << what;
  EXPECT_EQ(a.crossed_j, b.crossed_j) << what;
}

// The same bits everywhere: for numbers == is bit equality, +0 and -0 aside (a force of -0 is
// one of +0), and NaN fails.
void expect_same_bits(const ForceResult& a, const ForceResult& b, const char* what) {
  ASSERT_EQ(a.fx.size(), b.fx.size());
  const auto same = [](double x, double y) { return x == y; };
  for (std::size_t i = 0; i < a.fx.size(); ++i) {
    ASSERT_TRUE(same(a.fx[i], b.fx[i])) << what << " particle " << i;
    ASSERT_TRUE(same(a.fy[i], b.fy[i])) << what << " particle " << i;
    ASSERT_TRUE(same(a.tau[i], b.tau[i])) << what << " particle " << i;
  }
  EXPECT_TRUE(same(a.energy, b.energy)) << what;
  EXPECT_TRUE(same(a.wxx, b.wxx)) << what;
  EXPECT_TRUE(same(a.wxy, b.wxy)) << what;
  EXPECT_TRUE(same(a.wyx, b.wyx)) << what;
  EXPECT_TRUE(same(a.wyy, b.wyy)) << what;
  EXPECT_EQ(a.contacts, b.contacts) << what;
  EXPECT_EQ(a.deep_contacts, b.deep_contacts) << what;
  EXPECT_EQ(a.min_r_over_d, b.min_r_over_d) << what;
  EXPECT_EQ(a.min_gap, b.min_gap) << what;
  EXPECT_EQ(a.crossed_i, b.crossed_i) << what;
  EXPECT_EQ(a.crossed_j, b.crossed_j) << what;
}

struct Case {
  double alpha;
  std::size_t N;
  std::uint64_t seed;
};

// Dense random configurations (phi = 0.9, spines never crossing, overlaps up to r ~ 1e-3 d) with a
// random strain coordinate in (-1/2, 1/2].
Configuration dense(const Case& k) {
  test::Rng rng(k.seed);
  return test::random_configuration(k.N, k.alpha, 0.9, rng);
}

class KernelsAgree : public ::testing::TestWithParam<double> {};

// Both kernels evaluate the one pair law (pair_law.hpp) and add in pair order: the same bits.
TEST_P(KernelsAgree, FastMatchesReferenceOnDenseRandomConfigurations) {
  const double alpha = GetParam();
  // N = 61: records packed 8 at a time and the rest one by one.
  for (const Case k :
       {Case{alpha, 64, 101}, Case{alpha, 128, 102}, Case{alpha, 256, 103}, Case{alpha, 61, 105}}) {
    const Configuration c = dense(k);
    Pairs a, b;
    test::all_pairs(c.size(), a, b);
    const ForceResult ref = forces(c, a, b, KernelKind::Reference);
    const ForceResult fast = forces(c, a, b, KernelKind::Fast);
    expect_same_bits(ref, fast, "fast vs reference");
    if (HasFatalFailure()) return;
    EXPECT_FALSE(ref.crossed());
    EXPECT_GT(ref.contacts, static_cast<long long>(k.N));  // dense: about 2+ contacts each
    EXPECT_GT(ref.energy, 0.0);
    // Without extras: the same forces and torques, bit for bit.
    for (const KernelKind kind : {KernelKind::Reference, KernelKind::Fast}) {
      const ForceResult with = kind == KernelKind::Fast ? fast : ref;
      const ForceResult without = forces(c, a, b, kind, Extras::No);
      EXPECT_EQ(without.fx, with.fx);
      EXPECT_EQ(without.fy, with.fy);
      EXPECT_EQ(without.tau, with.tau);
      // The sample's extras: the same sums and counts as with the gaps, and no gaps.
      ForceResult sums = forces(c, a, b, kind, Extras::Yes);
      EXPECT_TRUE(sums.min_gap.empty());
      sums.min_gap = with.min_gap;
      expect_same_bits(with, sums, "extras without gaps");
    }
    // Over a neighbour list (different pair order: rounding only).
    NeighborList nl(0.3);
    nl.build(c, 0.0);
    ForceResult via_list;
    compute_forces(c, nl, KernelKind::Fast, Extras::Yes, via_list);
    expect_agree(ref, via_list, 1e-12, "neighbour list vs all pairs");
  }
}

INSTANTIATE_TEST_SUITE_P(Alphas, KernelsAgree, ::testing::Values(0.0, 0.01, 1.0, 4.0));

// The near list (near_list.hpp) that an evaluation takes: the pairs of its list whose spine
// distance (closest_points, the branchy form) is below d + reach, in the list's order, the same
// from both kernels; the taking evaluation's results are those of a plain one, and forces over the
// near list have the bits of forces over the whole list (pairs apart add only zeros).
TEST(NearList, HoldsThePairsWithinReachAndItsForcesHaveTheBitsOfTheWholeList) {
  for (const double alpha : {0.0, 0.01, 1.0, 4.0}) {
    const Configuration c = dense({alpha, 128, 106});
    NeighborList nl(0.3);
    nl.build(c, 0.0);
    const ForceResult whole = [&] {
      ForceResult r;
      compute_forces(c, nl, KernelKind::Reference, Extras::Yes, r);
      return r;
    }();
    for (const double reach : {0.0, 0.02, 0.1, 0.3}) {
      // Which pairs are within reach, by the branchy distance; those within rounding of the
      // edge may go either way.
      std::vector<int> expect(nl.size());  // 1 in, 0 out, -1 either
      long long within = 0;
      for (std::size_t k = 0; k < nl.size(); ++k) {
        const std::int32_t i = nl.first()[k], j = nl.second()[k];
        double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
        c.box.nearest_image(dx, dy);
        const ClosestPoints cp =
            closest_points({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]});
        const double edge = c.R[i] + c.R[j] + reach;
        expect[k] = cp.crossed || cp.r < edge - 1e-12 ? 1 : (cp.r > edge + 1e-12 ? 0 : -1);
        within += expect[k] == 1;
      }
      std::vector<std::int32_t> taken_first;
      for (const KernelKind kind : {KernelKind::Reference, KernelKind::Fast}) {
        const char* what = kind == KernelKind::Fast ? "fast" : "reference";
        NearList near;
        near.reach = reach;
        ForceResult taking;
        compute_forces(c, nl, kind, Extras::Yes, taking, &near);
        expect_same_bits(whole, taking, what);
        // A subsequence of the list in its order: walk both.
        std::size_t k = 0;
        for (std::size_t q = 0; q < near.size(); ++q, ++k) {
          while (k < nl.size() &&
                 (nl.first()[k] != near.first[q] || nl.second()[k] != near.second[q])) {
            ASSERT_NE(expect[k], 1) << what << " reach " << reach << ": pair " << k << " left out";
            ++k;
          }
          ASSERT_LT(k, nl.size()) << what << " reach " << reach << ": not in list order";
          ASSERT_NE(expect[k], 0) << what << " reach " << reach << ": pair " << k << " taken";
        }
        for (; k < nl.size(); ++k) ASSERT_NE(expect[k], 1) << what << ": pair " << k << " left out";
        EXPECT_GE(static_cast<long long>(near.size()), within);
        if (kind == KernelKind::Reference)
          taken_first = near.first;
        else
          EXPECT_EQ(near.first, taken_first) << "the kernels take different lists";
        ForceResult over;
        compute_forces(c, near, kind, Extras::Yes, over);
        expect_same_bits(whole, over, what);
        // Taking a near list from its own pairs would rewrite them while they are read: refused.
        NearList again = near;
        EXPECT_THROW(compute_forces(c, again.first, again.second, kind, Extras::No, over, &again),
                     Error);
        if (reach == 0.0) {
          EXPECT_EQ(static_cast<long long>(near.size()), whole.contacts);
        } else if (reach < nl.skin()) {
          EXPECT_LT(near.size(), nl.size());  // it leaves pairs out
        } else {
          EXPECT_EQ(near.size(), nl.size());  // the list's own reach: every pair
        }
      }
    }
  }
}

// ForcesDone: ranges of particles that follow each other and cover them all, each handed out
// with its final forces, torques and gaps (the bits the evaluation ends with, which are the
// reference kernel's). The fast kernel hands them out as it goes over a neighbour list and over a
// near list taken from one of more particles than its threshold (set to 0 here but in one case,
// where the default is above N); over a near list taken from explicit pairs, below the
// threshold and from the reference kernel, once at the end. N = 6000: the fast kernel packs its
// records as it goes (RecordPacker), with random positions (partners anywhere in memory, most of
// them far ahead) and sorted along the cell grid (as in runs). Each evaluation follows one of
// another configuration, so that no record left from the last evaluation can stand in for one not
// packed. With SlabSums::Yes, each range's forces are at the start of the arrays while it is
// handed out (and only then).
TEST(ForceField, ForcesDoneHandsOutEveryParticleOnceWithItsFinalForces) {
  for (const double alpha : {0.01, 4.0}) {
    for (const bool sorted : {false, true}) {
      Configuration c = dense({alpha, 6000, 107});
      // As it goes above `above` particles (one case at the default, above 6000).
      const std::size_t above = sorted || alpha < 1 ? 0 : ForcesDone::kDefaultAbove;
      if (sorted) gather(c, cell_order(c, 0.3));
      Configuration other = c;
      for (double& x : other.x) x += 0.37;
      for (double& uy : other.uy) uy = -uy;
      const std::size_t n = c.size();
      NeighborList nl(0.3);
      nl.build(c, 0.0);
      ForceResult whole, scratch;
      NearList near, loose;
      near.reach = loose.reach = 0.05;
      compute_forces(c, nl, KernelKind::Reference, Extras::Gaps, whole, &near);
      compute_forces(c, nl.first(), nl.second(), KernelKind::Reference, Extras::No, whole, &loose);
      compute_forces(c, nl, KernelKind::Reference, Extras::Gaps, whole);
      ASSERT_TRUE(near.ordered);
      ASSERT_FALSE(loose.ordered);
      ASSERT_EQ(near.first, loose.first);
      for (const KernelKind kind : {KernelKind::Reference, KernelKind::Fast}) {
        for (const SlabSums slab : {SlabSums::No, SlabSums::Yes})
          for (const int over : {0, 1, 2}) {  // the neighbour list, the near list, the loose one
            const std::string what =
                std::string(kind == KernelKind::Fast ? "fast" : "reference") + " over " +
                (over == 0   ? "list"
                 : over == 1 ? "near"
                             : "loose") +
                ", alpha " + std::to_string(alpha) + (sorted ? ", sorted" : ", random") +
                (slab == SlabSums::Yes ? ", slab sums" : "");
            ForceResult out, seen;
            seen.fx.assign(n, std::nan("")), seen.fy = seen.fx, seen.tau = seen.fx;
            seen.min_gap = seen.fx;
            std::vector<std::pair<std::size_t, std::size_t>> ranges;
            auto record = [&](std::size_t lo, std::size_t hi) {
              ranges.emplace_back(lo, hi);
              const std::size_t at = slab == SlabSums::Yes ? lo : 0;
              for (std::size_t i = lo; i < hi && i < n; ++i) {
                seen.fx[i] = out.fx[i - at], seen.fy[i] = out.fy[i - at];
                seen.tau[i] = out.tau[i - at], seen.min_gap[i] = out.min_gap[i];
              }
            };
            const ForcesDone done(record, above, nullptr, slab);
            compute_forces(other, nl, kind, Extras::No, scratch);
            if (over == 0) compute_forces(c, nl, kind, Extras::Gaps, out, nullptr, &done);
            if (over == 1) compute_forces(c, near, kind, Extras::Gaps, out, &done);
            if (over == 2) compute_forces(c, loose, kind, Extras::Gaps, out, &done);
            if (slab == SlabSums::Yes) {
              // Nothing is promised of the arrays after the evaluation: the forces as handed out.
              out.fx = seen.fx, out.fy = seen.fy, out.tau = seen.tau;
            }
            expect_same_bits(whole, out, what.c_str());
            ASSERT_FALSE(ranges.empty()) << what;
            EXPECT_EQ(ranges.front().first, 0u) << what;
            EXPECT_EQ(ranges.back().second, n) << what;
            for (std::size_t k = 1; k < ranges.size(); ++k)
              EXPECT_EQ(ranges[k].first, ranges[k - 1].second) << what << ": range " << k;
            for (std::size_t i = 0; i < n; ++i) {
              ASSERT_EQ(seen.fx[i], out.fx[i]) << what << ": particle " << i << " handed out early";
              ASSERT_EQ(seen.fy[i], out.fy[i]) << what << ": particle " << i;
              ASSERT_EQ(seen.tau[i], out.tau[i]) << what << ": particle " << i;
              ASSERT_EQ(seen.min_gap[i], out.min_gap[i]) << what << ": particle " << i;
            }
            if (kind == KernelKind::Fast && over < 2 && n > above) {
              EXPECT_GE(ranges.size(), n / (2 * kForcesDoneSlab)) << what;
              for (std::size_t k = 0; k + 1 < ranges.size(); ++k)
                EXPECT_GE(ranges[k].second - ranges[k].first, kForcesDoneSlab) << what;
            } else {
              EXPECT_EQ(ranges.size(), 1u) << what;
            }
          }
      }
    }
  }
}

// pair_window on lists sorted along the cell grid (N = 6000, as in runs): every index of a block
// below far_from is within span of the block's first particle, and some index reaches it; every
// pair whose partners are more than N/2 apart (across the box's edge in y) has its second from
// far_from on, and one of them lies in the first 64 particles there; far_from is a multiple of 64.
// Unsorted (random positions) the span is most of the particles and no ring is kept; a list whose
// block starts with a pair that is not its lowest has no window.
TEST(ForceField, PairWindowBoundsEveryBlockAndSetsApartThePartnersAcrossTheEdge) {
  for (const double alpha : {0.01, 4.0}) {
    for (const bool sorted : {true, false}) {
      Configuration c = dense({alpha, 6000, 108});
      if (sorted) gather(c, cell_order(c, 0.3));
      const std::size_t n = c.size();
      NeighborList nl(0.3);
      nl.build(c, 0.0);
      const Pairs& a = nl.first();
      const Pairs& b = nl.second();
      const PairWindow w = pair_window(a, b, n);
      const std::string what = "alpha " + std::to_string(alpha) + (sorted ? ", sorted" : "");
      ASSERT_TRUE(w.any()) << what;
      EXPECT_EQ(w.far_from % PairWindow::kAlign, 0u) << what;
      std::size_t reached = 0;
      bool edge_near_far_from = false;
      for (std::size_t p = 0; p < a.size(); ++p) {
        const std::size_t lo = std::size_t(a[p / kPairLanes * kPairLanes]);
        for (const std::int32_t q : {a[p], b[p]}) {
          if (std::size_t(q) >= w.far_from) continue;
          ASSERT_LE(std::size_t(q) - lo, w.span) << what << ": pair " << p;
          reached = std::max(reached, std::size_t(q) - lo);
        }
        if (std::size_t(b[p]) > std::size_t(a[p]) + n / 2) {
          ASSERT_GE(std::size_t(b[p]), w.far_from) << what << ": pair " << p;
          edge_near_far_from |= std::size_t(b[p]) < w.far_from + PairWindow::kAlign;
        }
      }
      EXPECT_EQ(reached, w.span) << what;
      if (sorted) {
        EXPECT_TRUE(edge_near_far_from) << what;
        EXPECT_GT(w.far_from, n - n / 8) << what;
        EXPECT_LT(w.span, n / 8) << what;
        EXPECT_GT(ring_slots(n, w), 0u) << what;
      } else {
        EXPECT_GT(w.span, n / 4) << what;
        EXPECT_EQ(ring_slots(n, w), 0u) << what;
      }
      // Out of order within the first block (with AVX-512 a whole block is checked 16 lanes at
      // a time, elsewhere pair by pair).
      Pairs fa = a, sb = b;
      std::reverse(fa.begin(), fa.begin() + kPairLanes);
      std::reverse(sb.begin(), sb.begin() + kPairLanes);
      ASSERT_NE(fa[0], a[0]) << what;
      EXPECT_FALSE(pair_window(fa, sb, n).any()) << what;
    }
  }
}

// With the lists' windows the fast kernel keeps its records and sums in a ring of slots (and the
// particles across the box's edge apart): the bits of the kernel with whole arrays, and of the
// reference kernel, over the neighbour list and the near list (N = 6000, sorted as in runs),
// particles handed out as before. Each evaluation follows one of another configuration, so that
// no slot left from the last can stand in for one not filled. A window that is not the list's
// stops the evaluation (std::logic_error) when a block leaves it, and the next evaluation is
// whole.
TEST(ForceField, ARingOfSlotsChangesNoBit) {
  for (const double alpha : {0.01, 4.0}) {
    Configuration c = dense({alpha, 6000, 109});
    gather(c, cell_order(c, 0.3));
    Configuration other = c;
    for (double& x : other.x) x += 0.29;
    const std::size_t n = c.size();
    NeighborList nl(0.3);
    nl.build(c, 0.0);
    ForceResult ref, whole, scratch;
    NearList near;
    near.reach = 0.05;
    compute_forces(c, nl, KernelKind::Fast, Extras::No, scratch, &near);
    compute_forces(c, nl, KernelKind::Reference, Extras::Gaps, ref);
    const PairWindow wl = pair_window(nl.first(), nl.second(), n);
    const PairWindow wn = pair_window(near.first, near.second, n);
    for (const int over : {0, 1}) {
      const std::string what =
          std::string(over == 0 ? "list" : "near") + ", alpha " + std::to_string(alpha);
      const PairWindow& w = over == 0 ? wl : wn;
      ASSERT_GT(ring_slots(n, w), 0u) << what;
      ForceResult out;
      std::vector<std::pair<std::size_t, std::size_t>> ranges;
      std::vector<double> seen(n, std::nan(""));
      auto record = [&](std::size_t lo, std::size_t hi) {
        ranges.emplace_back(lo, hi);
        for (std::size_t i = lo; i < hi; ++i) seen[i] = out.tau[i];
      };
      auto ignore = [](std::size_t, std::size_t) {};
      const ForcesDone in_ring(record, 0, &w), in_whole(record, 0), before(ignore, 0, &w);
      for (const ForcesDone* done : {&in_whole, &in_ring}) {
        ranges.clear();
        compute_forces(other, nl, KernelKind::Fast, Extras::Yes, scratch, nullptr, &before);
        const long long rings = ring_evaluations();
        if (over == 0) compute_forces(c, nl, KernelKind::Fast, Extras::Gaps, out, nullptr, done);
        if (over == 1) compute_forces(c, near, KernelKind::Fast, Extras::Gaps, out, done);
        EXPECT_EQ(ring_evaluations() - rings, done == &in_ring ? 1 : 0) << what;
        expect_same_bits(ref, out, what.c_str());
        if (done == &in_whole) whole = out;
        expect_same_bits(whole, out, what.c_str());
        ASSERT_GT(ranges.size(), 4u) << what;
        EXPECT_EQ(ranges.back().second, n) << what;
        for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i], out.tau[i]) << what << ": " << i;
      }
    }
    // Not the list's window: nothing set apart, and no room in a block.
    PairWindow none_apart;
    none_apart.far_from = n, none_apart.span = 0;
    ASSERT_GT(ring_slots(n, none_apart), 0u);
    auto ignore = [](std::size_t, std::size_t) {};
    const ForcesDone stale(ignore, 0, &none_apart);
    ForceResult out;
    EXPECT_THROW(compute_forces(c, nl, KernelKind::Fast, Extras::No, out, nullptr, &stale),
                 std::logic_error)
        << "alpha " << alpha;
    compute_forces(c, nl, KernelKind::Fast, Extras::Gaps, out);
    expect_same_bits(ref, out, "after the stale window");
  }
}

// A result reused from another evaluation (the integrator keeps two) holds nothing of it: the
// fast kernel writes every entry instead of clearing first, the reference kernel clears.
TEST(ForceField, AReusedResultHoldsNothingOfItsLastEvaluation) {
  for (const KernelKind kind : {KernelKind::Reference, KernelKind::Fast}) {
    const Configuration c = dense({1.0, 128, 104});
    Pairs a, b;
    test::all_pairs(c.size(), a, b);
    const ForceResult fresh = forces(c, a, b, kind);
    ForceResult reused;
    const std::size_t n = c.size();
    reused.fx.assign(n + 7, std::nan(""));
    reused.fy.assign(n / 2, 1e300);
    reused.tau.assign(n, -1.0);
    reused.min_gap.assign(n, -2.0);
    compute_forces(c, a, b, kind, Extras::Gaps, reused);
    expect_same_bits(fresh, reused, kind == KernelKind::Fast ? "fast, reused" : "ref, reused");
    // Gaps not asked for: none left from the last evaluation either.
    compute_forces(c, a, b, kind, Extras::Yes, reused);
    EXPECT_TRUE(reused.min_gap.empty());
  }
}

// The contact types really occur in these configurations (otherwise the comparison above would
// not exercise the side-to-side and tip paths).
TEST(ForceField, DenseConfigurationsContainEveryContactType) {
  // (At alpha = 0.01 nearly every closest point is a spine end: tip-to-tip dominates there.)
  for (const double alpha : {1.0, 4.0}) {
    const Configuration c = dense({alpha, 256, 104});
    int n[3] = {0, 0, 0};
    for (std::size_t i = 0; i < c.size(); ++i)
      for (std::size_t j = i + 1; j < c.size(); ++j) {
        double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
        c.box.nearest_image(dx, dy);
        Contact ct;
        if (evaluate_contact({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}, c.R[i],
                             c.R[j], ct) == ContactStatus::Touching)
          ++n[static_cast<int>(ct.type)];
      }
    EXPECT_GT(n[0], 5) << alpha;
    EXPECT_GT(n[1], 50) << alpha;
    EXPECT_GT(n[2], 5) << alpha;
  }
}

TEST(ForceField, CrossingDetectedByBothKernelsWithTheSamePair) {
  for (const double alpha : {0.0, 1.0, 4.0}) {
    Configuration c = dense({alpha, 128, 105});
    Pairs a, b;
    test::all_pairs(c.size(), a, b);
    // Cross 90 with 17 (X through 17's centre; for disks: coincident centres), then 40 with 3.
    // In the pair order of the list the first crossing is (3, 40).
    for (const auto& [m, q] : {std::pair<std::size_t, std::size_t>{17, 90}, {3, 40}}) {
      c.x[q] = c.x[m] + 0.1 * c.A[m] * c.ux[m];
      c.y[q] = c.y[m] + 0.1 * c.A[m] * c.uy[m];
      c.set_angle(q, c.theta[m] + 1.3);
    }
    // The first crossing in list order, by the independent test.
    std::int32_t fi = -1, fj = -1;
    for (std::size_t k = 0; k < a.size() && fi < 0; ++k) {
      const bool crossed = alpha > 0 ? test::naive_pair_crossed(c, a[k], b[k])
                                     : (c.x[a[k]] == c.x[b[k]] && c.y[a[k]] == c.y[b[k]]);
      if (crossed) fi = a[k], fj = b[k];
    }
    ASSERT_GE(fi, 0);
    const ForceResult ref = forces(c, a, b, KernelKind::Reference);
    const ForceResult fast = forces(c, a, b, KernelKind::Fast);
    EXPECT_TRUE(ref.crossed());
    EXPECT_EQ(ref.crossed_i, fi) << alpha;
    EXPECT_EQ(ref.crossed_j, fj) << alpha;
    EXPECT_EQ(fast.crossed_i, fi) << alpha;
    EXPECT_EQ(fast.crossed_j, fj) << alpha;
    // Everything else still agrees (the crossed pairs contribute nothing to either).
    expect_same_bits(ref, fast, "with crossings");
    // A near list holds crossed pairs, however far apart the spine ends are (an X through the
    // middle of two long rods): forces over it find the same first crossing.
    for (const KernelKind kind : {KernelKind::Reference, KernelKind::Fast}) {
      NearList near;
      near.reach = 0;
      ForceResult taking, over;
      compute_forces(c, a, b, kind, Extras::Gaps, taking, &near);
      compute_forces(c, near, kind, Extras::Gaps, over);
      for (const auto& [m, q] : {std::pair<std::int32_t, std::int32_t>{17, 90}, {3, 40}}) {
        bool held = false;
        for (std::size_t k = 0; k < near.size(); ++k)
          held |= near.first[k] == m && near.second[k] == q;
        EXPECT_TRUE(held) << alpha << ": crossed pair " << m << ", " << q << " left out";
      }
      EXPECT_EQ(over.crossed_i, fi) << alpha;
      EXPECT_EQ(over.crossed_j, fj) << alpha;
      expect_same_bits(ref, over, "over the near list, with crossings");
    }
    // Through the Lees-Edwards boundary: the crossing is found at the image.
    Configuration moved = c;
    moved.y[fj] += moved.box.L;
    moved.x[fj] += moved.box.gamma * moved.box.L;
    for (const KernelKind kind : {KernelKind::Reference, KernelKind::Fast}) {
      const ForceResult r = forces(moved, a, b, kind);
      EXPECT_EQ(r.crossed_i, fi) << alpha;
      EXPECT_EQ(r.crossed_j, fj) << alpha;
    }
  }
}

TEST(ForceField, MomentumAndAngularMomentumBalance) {
  for (const double alpha : {0.0, 0.01, 1.0, 4.0}) {
    const Configuration c = dense({alpha, 256, 106});
    Pairs a, b;
    test::all_pairs(c.size(), a, b);
    for (const KernelKind kind : {KernelKind::Reference, KernelKind::Fast}) {
      const ForceResult r = forces(c, a, b, kind);
      double sx = 0, sy = 0, mag = 0, st = 0, tmag = 0;
      for (std::size_t i = 0; i < c.size(); ++i) {
        sx += r.fx[i], sy += r.fy[i], mag += std::abs(r.fx[i]) + std::abs(r.fy[i]);
        st += r.tau[i], tmag += std::abs(r.tau[i]);
      }
      // Each pair adds +F and -F: the total vanishes up to the rounding of the sums.
      EXPECT_LT(std::abs(sx), 1e-14 * mag) << alpha;
      EXPECT_LT(std::abs(sy), 1e-14 * mag) << alpha;
      // Total torque balances the antisymmetric part of the virial:
      // sum_i tau_i = -sum_pairs (r_i - r_j) x F_ij = -(wxy - wyx).
      const double wa = std::abs(r.wxy) + std::abs(r.wyx);
      EXPECT_NEAR(st + (r.wxy - r.wyx), 0.0, 1e-12 * (tmag + wa)) << alpha;
    }
  }
}

// p_el = W / L^2 must equal -(1/L^2) sum_i sum_j s_ij (x) F_ij from the contact arms: for each
// contact, s_ij (x) F_ij + s_ji (x) F_ji = (s_ij - s_ji) (x) F_ij = -(r_i - r_j) (x) F_ij.
TEST(ForceField, VirialEqualsMinusSumOfArmsTimesForces) {
  for (const double alpha : {0.0, 0.01, 1.0, 4.0}) {
    const Configuration c = dense({alpha, 128, 107});
    Pairs a, b;
    test::all_pairs(c.size(), a, b);
    double p[2][2] = {{0, 0}, {0, 0}}, energy = 0;
    long long contacts = 0;
    for (std::size_t k = 0; k < a.size(); ++k) {
      const std::size_t i = a[k], j = b[k];
      double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
      test::naive_nearest_image(c.box.L, c.box.gamma, dx, dy);
      Contact ct;
      if (evaluate_contact({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}, c.R[i],
                           c.R[j], ct) != ContactStatus::Touching)
        continue;
      ++contacts;
      energy += ct.energy;
      const double si[2] = {ct.arm_ix, ct.arm_iy}, sj[2] = {ct.arm_jx, ct.arm_jy};
      const double F[2] = {ct.fx, ct.fy};
      for (int u = 0; u < 2; ++u)
        for (int v = 0; v < 2; ++v) p[u][v] -= si[u] * F[v] + sj[u] * (-F[v]);
    }
    const double L2 = c.box.L * c.box.L;
    for (const KernelKind kind : {KernelKind::Reference, KernelKind::Fast}) {
      const ForceResult r = forces(c, a, b, kind);
      const double w[2][2] = {{r.wxx, r.wxy}, {r.wyx, r.wyy}};
      const double scale = (std::abs(p[0][0]) + std::abs(p[1][1])) / L2;
      // Arms are up to ~8 long and cancel to |r_i - r_j|: ~1e-15 relative per pair.
      for (int u = 0; u < 2; ++u)
        for (int v = 0; v < 2; ++v)
          EXPECT_NEAR(w[u][v] / L2, p[u][v] / L2, 1e-12 * scale) << alpha << " " << u << v;
      EXPECT_EQ(r.contacts, contacts);
      EXPECT_NEAR(r.energy, energy, 1e-12 * energy);
    }
  }
}

// --- Invariances --------------------------------------------------------------------------------

// The moved configuration differs from the original only by rounding of positions (~eps L with
// L <= 60), which moves forces by ~1e-14 relative to their size and, through |d|/r at the deepest
// contacts, at most ~1e-11.
constexpr double kInvariantTol = 1e-10;

void expect_invariant(const Configuration& c, const Configuration& moved, const char* what) {
  Pairs a, b;
  test::all_pairs(c.size(), a, b);
  for (const KernelKind kind : {KernelKind::Reference, KernelKind::Fast}) {
    const ForceResult r0 = forces(c, a, b, kind), r1 = forces(moved, a, b, kind);
    expect_agree(r0, r1, kInvariantTol, what);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(ForceField, InvariantUnderUniformShift) {
  test::Rng rng(108);
  for (const double alpha : {0.0, 0.01, 1.0, 4.0}) {
    const Configuration c = dense({alpha, 128, 109});
    for (int rep = 0; rep < 3; ++rep) {
      Configuration moved = c;
      const double sx = rng.uniform(-2, 2) * c.box.L, sy = rng.uniform(-2, 2) * c.box.L;
      for (std::size_t i = 0; i < c.size(); ++i) moved.x[i] += sx, moved.y[i] += sy;
      expect_invariant(c, moved, "shift, unwrapped");
      moved.wrap_all();
      expect_invariant(c, moved, "shift, wrapped");
      if (HasFatalFailure()) return;
    }
  }
}

TEST(ForceField, InvariantUnderLeesEdwardsImages) {
  test::Rng rng(110);
  for (const double alpha : {0.0, 0.01, 1.0, 4.0}) {
    const Configuration c = dense({alpha, 128, 111});
    // Move a random half of the particles to their image one box up or down
    // (y -> y +- L, x -> x +- gamma L), several boxes for some.
    Configuration moved = c;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (rng.chance(0.5)) continue;
      const double m = rng.chance(0.8) ? (rng.chance(0.5) ? 1.0 : -1.0) : 2.0;
      moved.y[i] += m * c.box.L;
      moved.x[i] += m * c.box.gamma * c.box.L + (rng.chance(0.3) ? c.box.L : 0.0);
    }
    expect_invariant(c, moved, "Lees-Edwards images");
    moved.wrap_all();
    expect_invariant(c, moved, "Lees-Edwards images, wrapped back");
    // The particles near the top and bottom edges: put each at its image across the boundary.
    Configuration edge = c;
    int crossed_edge = 0;
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (edge.y[i] > 0.3 * c.box.L) {
        edge.y[i] -= c.box.L, edge.x[i] -= c.box.gamma * c.box.L, ++crossed_edge;
      } else if (edge.y[i] < -0.3 * c.box.L) {
        edge.y[i] += c.box.L, edge.x[i] += c.box.gamma * c.box.L, ++crossed_edge;
      }
    }
    EXPECT_GT(crossed_edge, 10);
    expect_invariant(c, edge, "edge particles across the boundary");
    if (HasFatalFailure()) return;
  }
}

TEST(ForceField, InvariantUnderGammaPlusMinusOne) {
  for (const double alpha : {0.0, 0.01, 1.0, 4.0}) {
    const Configuration c = dense({alpha, 128, 112});
    for (const double shift : {1.0, -1.0, 2.0}) {
      Configuration moved = c;
      moved.box.gamma += shift;
      expect_invariant(c, moved, "gamma + integer");
      if (HasFatalFailure()) return;
    }
  }
}

// --- Near-parallel pairs ------------------------------------------------------------------------

// Pairs of rods side by side, exactly parallel or turned by a tiny angle around the threshold
// |sin| = 1e-8 of the midpoint rule, antiparallel, end to end, and across the Lees-Edwards
// boundary, in an otherwise dilute system: both kernels must give the same forces as the contact
// law pair by pair.
TEST(ForceField, NearParallelPairsHandledIdentically) {
  Configuration c = make_bidisperse(64, 2.0, 0.05, 1.4);
  c.box.gamma = 0.37;
  const double L = c.box.L;
  test::Rng rng(113);
  for (std::size_t i = 0; i < c.size(); ++i) {  // dilute background on a grid: no contacts
    c.x[i] = (static_cast<double>(i % 8) + 0.5) * L / 8;
    c.y[i] = (static_cast<double>(i / 8) + 0.5) * L / 8 - 0.5 * L;
    c.set_angle(i, rng.uniform(-kPi, kPi));
  }
  // (tilt, offset along, offset across, antiparallel?) of the pair of particles 2k, 2k+1 (all
  // small: A = 1, d = 1).
  struct Spec {
    double tilt, along, across;
    bool anti;
  };
  const Spec specs[] = {
      {0.0, 0.4, 0.9, false},   {0.0, -0.3, 0.95, true}, {5e-9, 0.2, 0.8, false},
      {-5e-9, 0.7, 0.95, true}, {2e-8, 0.3, 0.9, false}, {-2e-8, -0.5, 0.93, false},
      {1e-7, 0.1, 0.85, true},  {0.0, 2.5, 0.2, false},  {0.0, 0.0, 0.6, false},
      {1e-12, 1.2, 0.7, false}, {0.0, 0.5, 0.9, false}};
  std::size_t slot = 0;
  for (const Spec& s : specs) {
    const std::size_t i = 2 * slot, j = 2 * slot + 1;
    const bool across_boundary = slot == 10;
    ++slot;
    const double th = rng.uniform(-kPi, kPi);
    c.set_angle(i, th);
    const test::Vec u{std::cos(th), std::sin(th)}, n{-u.y, u.x};
    test::Vec rj = test::Vec{c.x[i], c.y[i]} + s.along * u + s.across * n;
    if (across_boundary) {  // put i just below the top edge and j's image across it
      c.y[i] = 0.5 * L - 0.2;
      rj = test::Vec{c.x[i], c.y[i]} + s.along * u + s.across * n;
    }
    c.x[j] = rj.x, c.y[j] = rj.y;
    c.set_angle(j, th + s.tilt + (s.anti ? kPi : 0.0));
    if (s.tilt == 0.0) {  // exactly parallel: copy u (cos/sin of th + pi are not exactly -u)
      c.ux[j] = s.anti ? -c.ux[i] : c.ux[i];
      c.uy[j] = s.anti ? -c.uy[i] : c.uy[i];
    }
  }
  c.wrap_all();
  Pairs a, b;
  test::all_pairs(c.size(), a, b);
  const ForceResult ref = forces(c, a, b, KernelKind::Reference);
  const ForceResult fast = forces(c, a, b, KernelKind::Fast);
  ASSERT_FALSE(ref.crossed());
  // The special pairs go through the same contact law in both kernels.
  expect_same_bits(ref, fast, "near-parallel pairs");
  // Pair by pair against the contact law.
  int midpoint = 0, side = 0;
  for (std::size_t k = 0; k < slot; ++k) {
    const std::size_t i = 2 * k, j = 2 * k + 1;
    double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
    c.box.nearest_image(dx, dy);
    Contact ct;
    ASSERT_EQ(evaluate_contact({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}, c.R[i],
                               c.R[j], ct),
              ContactStatus::Touching)
        << k;
    midpoint += ct.parallel_midpoint;
    side += ct.type == ContactType::SideToSide;
    for (const ForceResult* r : {&ref, &fast}) {
      EXPECT_NEAR(r->fx[i], ct.fx, 1e-15) << k;
      EXPECT_NEAR(r->fy[i], ct.fy, 1e-15) << k;
      EXPECT_NEAR(r->fx[j], -ct.fx, 1e-15) << k;
      EXPECT_NEAR(r->tau[i], ct.torque_i, 1e-14) << k;
      EXPECT_NEAR(r->tau[j], ct.torque_j, 1e-14) << k;
    }
  }
  EXPECT_GE(midpoint, 6);  // tilts 0 and +-5e-9, 1e-12 side by side
  EXPECT_GE(side, 9);
  EXPECT_EQ(ref.contacts, static_cast<long long>(slot));
}

}  // namespace
}  // namespace sphero
