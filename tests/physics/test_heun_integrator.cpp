// The Heun integrator under Lees-Edwards shear (SPEC section 1, "Dissipation and motion"):
// (a) its neighbour list never misses a touching pair, at either stage, through several strain
//     wraps at high density (brute force over all pairs at every stage);
// (b) it does not rebuild needlessly (builds per unit strain against the rebuild bound);
// (c) fast and reference kernels give the same trajectory to the bit, each bit-for-bit
// reproducible; (d) an observer does not change the trajectory (bitwise); (e) crossed spines and
// non-finite state stop the run with a RunError naming the particles, the
//     step and the strain;
// (f) the second stage sees the unwrapped predictor x* = x + dt k1 at gamma + gdot dt, and the
//     step is x + dt (k1 + k2)/2, wrapped only at the end (an independent re-computation); large
//     rotations take the exact path at both stages.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "relaxed_state.hpp"
#include "same_bits.hpp"
#include "sphero/core/error.hpp"
#include "sphero/dynamics/heun_integrator.hpp"
#include "sphero/dynamics/initial_state.hpp"
#include "sphero/forces/contact.hpp"
#include "sphero/geometry/neighbor_list.hpp"
#include "sphero/measure/sampler.hpp"
#include "ulps.hpp"

namespace sphero {
namespace {

using test::same_bits;
bool same_bits(const DynamicState& a, const DynamicState& b) {
  const Configuration &p = a.config, &q = b.config;
  return same_bits(p.x, q.x) && same_bits(p.y, q.y) && same_bits(p.ux, q.ux) &&
         same_bits(p.uy, q.uy) && same_bits(p.theta, q.theta) && p.box.gamma == q.box.gamma &&
         a.strain == b.strain && a.step == b.step && same_bits(a.dnx, b.dnx) &&
         same_bits(a.dny, b.dny) && same_bits(a.list_ref.x, b.list_ref.x) &&
         a.list_ref.builds == b.list_ref.builds;
}

// Smallest even N whose box passes the nearest-image rule (computed here, not by validate_box).
std::size_t smallest_n(double alpha, double phi, double skin = 0.3) {
  for (std::size_t n = 2;; n += 2) {
    const Configuration c = make_bidisperse(n, alpha, phi, 1.4);
    if (c.box.L >= NeighborList::min_box_length(c.max_reach(), skin)) return n;
  }
}

// Whole numbers in a message (so that "particle 3" is not matched by "13").
bool mentions(const std::string& m, long long v) {
  const std::string s = std::to_string(v);
  for (std::size_t p = m.find(s); p != std::string::npos; p = m.find(s, p + 1)) {
    const bool left =
        p == 0 || !(std::isdigit(static_cast<unsigned char>(m[p - 1])) || m[p - 1] == '.');
    const std::size_t e = p + s.size();
    const bool right =
        e == m.size() ||
        !(std::isdigit(static_cast<unsigned char>(m[e])) ||
          (m[e] == '.' && e + 1 < m.size() && std::isdigit(static_cast<unsigned char>(m[e + 1]))));
    if (left && right) return true;
  }
  return false;
}
// The number after the first occurrence of `key` in m (NaN when absent).
double number_after(const std::string& m, const std::string& key) {
  const std::size_t p = m.find(key);
  if (p == std::string::npos) return std::numeric_limits<double>::quiet_NaN();
  return std::strtod(m.c_str() + p + key.size(), nullptr);
}

// --- (a) the list never misses a contact --------------------------------------------------------

using PairSet = std::set<std::pair<std::int32_t, std::int32_t>>;

struct ContactAudit {
  long long stages = 0, touching = 0, missed = 0, crossed = 0, outside = 0;
  // Stages whose forces ran over the near list, the touching pairs checked there, missed there.
  long long near_stages = 0, near_touching = 0, near_missed = 0;
};

// Touching pairs by brute force over all pairs (nearest image, the contact law) against the list
// and, where the stage's forces run over it, the near list.
void audit(const Configuration& c, const NeighborList& nl, const NearList* near, ContactAudit& a) {
  PairSet listed, near_listed;
  for (std::size_t k = 0; k < nl.size(); ++k) listed.insert({nl.first()[k], nl.second()[k]});
  if (near)
    for (std::size_t k = 0; k < near->size(); ++k)
      near_listed.insert({near->first[k], near->second[k]});
  ++a.stages;
  a.near_stages += near != nullptr;
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.y[i] < -0.5 * c.box.L || c.y[i] >= 0.5 * c.box.L) ++a.outside;
    for (std::size_t j = i + 1; j < c.size(); ++j) {
      double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
      c.box.nearest_image(dx, dy);
      Contact ct;
      const ContactStatus st = evaluate_contact(
          {dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}, c.R[i], c.R[j], ct);
      if (st == ContactStatus::Apart) continue;
      if (st == ContactStatus::Crossed) ++a.crossed;
      ++a.touching;
      if (!listed.count({std::int32_t(i), std::int32_t(j)})) ++a.missed;
      if (!near) continue;
      ++a.near_touching;
      if (!near_listed.count({std::int32_t(i), std::int32_t(j)})) ++a.near_missed;
    }
  }
}

struct DenseCase {
  double alpha, phi;
  std::size_t N;
  double gdot;
  double near_reach = IntegratorParams{}.near_reach;
  double near_steps = IntegratorParams{}.near_steps;
};

class ListNeverMisses : public ::testing::TestWithParam<DenseCase> {};

TEST_P(ListNeverMisses, AtEveryStageThroughSeveralStrainWraps) {
  const DenseCase k = GetParam();
  const std::size_t N = k.N ? k.N : smallest_n(k.alpha, k.phi);
  Configuration c = test::relaxed_configuration(k.alpha, k.phi, N, 42);
  IntegratorParams p;
  p.gdot = k.gdot;
  p.near_reach = k.near_reach;
  p.near_steps = k.near_steps;
  HeunIntegrator h(p, c);
  ContactAudit a;
  h.set_stage_hook([&](const Configuration& cc, const NeighborList& nl, const NearList* near, int) {
    audit(cc, nl, near, a);
  });
  const double strain = 2.6;  // gamma wraps twice at least
  const long long steps = std::llround(strain / (p.gdot * p.dt));
  int wraps = 0;
  double prev = h.configuration().box.gamma;
  for (long long s = 0; s < steps; ++s) {
    h.step();
    if (h.configuration().box.gamma < prev) ++wraps;
    prev = h.configuration().box.gamma;
  }
  std::cout << "alpha " << k.alpha << " phi " << k.phi << " N " << N << " gdot " << k.gdot << ": "
            << a.stages << " stages, " << a.touching << " touching pairs checked, " << a.missed
            << " missed, " << h.list_builds() << " list builds, " << wraps << " wraps, "
            << a.outside << " predictor positions outside the cell; near list (reach at least "
            << k.near_reach << ", last " << h.near_list().reach << ") at " << a.near_stages
            << " stages, taken " << h.near_list().takes << " times, " << a.near_touching
            << " touching pairs checked, " << a.near_missed << " missed\n";
  EXPECT_EQ(a.stages, 2 * steps);
  EXPECT_EQ(a.missed, 0);
  EXPECT_EQ(a.near_missed, 0);
  EXPECT_EQ(a.near_stages, h.near_evaluations());
  EXPECT_GT(a.near_stages, a.stages / 5);  // the near list's bound is tested, not bypassed
  EXPECT_GT(h.near_list().takes, 100);
  EXPECT_EQ(a.crossed, 0);
  EXPECT_GE(wraps, 2);
  EXPECT_GT(a.touching, 5 * a.stages);  // dense: the check is not vacuous
  EXPECT_GT(h.list_builds(), 10);
}

// Smallest N (the list falls back to all pairs within range: the rebuild criterion is tested), and
// N large enough for a 3 x 3 cell grid (the sheared cell search is tested too); the near list as
// in runs (its reach grows with the motion, here to 0.1-0.15) and at a fixed reach of 0.02, so
// that its bound runs out every few steps.
INSTANTIATE_TEST_SUITE_P(Dense, ListNeverMisses,
                         ::testing::Values(DenseCase{0.01, 0.85, 0, 0.1},
                                           DenseCase{4.0, 0.90, 0, 0.05},
                                           DenseCase{0.01, 0.85, 24, 0.1},
                                           DenseCase{4.0, 0.90, 64, 0.05},
                                           DenseCase{0.01, 0.85, 24, 0.1, 0.02, 0.0},
                                           DenseCase{4.0, 0.90, 64, 0.05, 0.02, 0.0}));

// In dense flow the non-affine motion alone triggers rebuilds often enough to hide a criterion
// that forgets the shear of the pairs (dgamma r_c). Here nothing but the host flow moves: two
// disks 0.5 apart in y, 5 apart in x (far beyond the list range 1.3) are sheared into contact at a
// strain of ~8.3. Until then no force acts, so only the strain term can put them on the list.
TEST(ListUnderShear, PairShearedIntoContactFromBeyondTheSkin) {
  Configuration c;
  c.resize(2);
  c.box.L = 20;
  c.R = {0.5, 0.5}, c.A = {0.0, 0.0};
  c.x = {5.0, 10.0}, c.y = {0.25, -0.25}, c.theta = {0.0, 0.0};
  c.set_angle(0, 0.0), c.set_angle(1, 0.0);
  IntegratorParams p;
  p.gdot = 0.1;
  HeunIntegrator h(p, c);
  ASSERT_EQ(h.neighbor_list().size(), 0u);
  ContactAudit a;
  h.set_stage_hook([&](const Configuration& cc, const NeighborList& nl, const NearList* near, int) {
    audit(cc, nl, near, a);
  });
  for (int s = 0; s < 6000; ++s) h.step();  // strain 12: in contact and out again
  const Configuration& f = h.configuration();
  double dx = f.x[0] - f.x[1], dy = f.y[0] - f.y[1];
  f.box.nearest_image(dx, dy);
  std::cout << a.touching << " touching stages, " << a.missed
            << " missed; |dy| after the encounter " << std::abs(dy) << "\n";
  EXPECT_GT(a.touching, 100);
  EXPECT_EQ(a.missed, 0);
  EXPECT_GT(std::abs(dy), 0.5 + 0.1);  // the disks pushed each other apart: they did interact
}

// --- (b) rebuilds are not needless ---------------------------------------------------------------

// Between builds the list bound grows by dgamma r_c (affine shear of pairs up to r_c apart) plus
// the sweep of the two fastest particles. In pure host flow a rod turns at most at rate
// gdot (1 + e)/2, so its tip sweeps at most A_max (1 + e)/2 per unit strain: one build per
//   skin / (r_c + (1 + e) A_max)     (r_c = 2 (A + R)_max + skin)
// of strain, and no fewer than one per skin / r_c.
TEST(ListRebuilds, PureHostFlowRebuildsAsTheBoundDictates) {
  const double alpha = 1.0, skin = 0.3;
  const int n = 6;
  const double a = 2 * (1 + alpha) * 0.7 + 1.0;
  Configuration c;
  c.resize(n * n);
  c.box.L = n * a;
  for (int i = 0; i < n * n; ++i) {
    c.R[i] = i % 2 ? 0.7 : 0.5;
    c.A[i] = alpha * c.R[i];
    c.x[i] = (i % n + 0.5) * a;
    c.y[i] = (i / n + 0.5) * a - 0.5 * c.box.L;
    c.set_angle(i, 0.7 * i);
  }
  IntegratorParams p;
  p.gdot = 0.1;  // isolated motion depends only on strain
  p.skin = skin;
  HeunIntegrator h(p, c);
  const long long b0 = h.list_builds();
  const double strain = 20;
  for (long long s = 0; s < std::llround(strain / (p.gdot * p.dt)); ++s) h.step();
  const double per_strain = double(h.list_builds() - b0) / strain;
  const double rc = 2 * c.max_reach() + skin, e = h.mobility().anisotropy[0];
  const double hi = (rc + (1 + e) * c.max_A()) / skin, lo = rc / skin;
  std::cout << "pure host flow: " << per_strain << " builds per unit strain (bound range " << lo
            << " .. " << hi << ")\n";
  EXPECT_LE(per_strain, hi * 1.02 + 1.0 / strain);  // 2%: the (1 + dgamma) factor of the bound
  EXPECT_GE(per_strain, lo - 1.0 / strain);
  EXPECT_EQ(h.neighbor_list().size(), 0u);
}

TEST(ListRebuilds, RelaxedDenseStateAtLowShearRate) {
  const double alpha = 1.0, phi = 0.8, skin = 0.3;
  const std::size_t N = smallest_n(alpha, phi) + 4;
  IntegratorParams p;
  p.gdot = 1e-4;
  p.skin = skin;
  HeunIntegrator h(p, test::relaxed_configuration(alpha, phi, N, 8));
  for (int s = 0; s < 20000; ++s) h.step();  // t = 400: the start-up overlaps have relaxed
  const long long b0 = h.list_builds();
  const double s0 = h.strain();
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < 250000; ++s) h.step();  // strain 0.5
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double strain = h.strain() - s0;
  const double per_strain = double(h.list_builds() - b0) / strain;
  const double rc = 2 * h.configuration().max_reach() + skin;
  const double e = h.mobility().anisotropy[0];
  const double affine = (rc + (1 + e) * h.configuration().max_A()) / skin;
  std::cout << "N " << N << " alpha " << alpha << " phi " << phi << " gdot 1e-4: " << per_strain
            << " list builds per unit strain (pure host flow: " << affine << "; " << secs
            << " s for 250000 steps)\n";
  RecordProperty("builds_per_unit_strain", std::to_string(per_strain));
  // Non-affine motion (rattling, rearrangements) adds to the host flow's rate: allow twice the
  // pure-flow rate. A criterion that rebuilt on the mean flow or on every step would give
  // ~r_c / skin per 0.02 strain or 5000 per unit strain.
  EXPECT_LE(per_strain, 2 * affine);
  EXPECT_GE(per_strain, rc / skin * 0.9);
}

// --- (c) kernels and reproducibility
// --------------------------------------------------------------

DynamicState run_steps(const Configuration& c, KernelKind kind, long long steps,
                       StepObserver* obs = nullptr) {
  IntegratorParams p;
  p.gdot = 1e-2;
  p.kernel = kind;
  HeunIntegrator h(p, c);
  for (long long s = 0; s < steps; ++s) h.step(obs);
  return h.state();
}

TEST(HeunKernels, FastAndReferenceGiveTheSameBitsAndEachIsBitReproducible) {
  for (const double alpha : {0.01, 1.0, 4.0}) {
    const Configuration c = test::relaxed_configuration(alpha, 0.88, 64, 77);
    const long long steps = 1000;
    const DynamicState f1 = run_steps(c, KernelKind::Fast, steps);
    const DynamicState f2 = run_steps(c, KernelKind::Fast, steps);
    const DynamicState r1 = run_steps(c, KernelKind::Reference, steps);
    const DynamicState r2 = run_steps(c, KernelKind::Reference, steps);
    EXPECT_TRUE(same_bits(f1, f2));
    EXPECT_TRUE(same_bits(r1, r2));
    // One pair law, sums in pair order: the kernels give the same trajectory to the bit.
    EXPECT_TRUE(same_bits(f1, r1)) << alpha;
    // And it moved: the comparison is not of two idle states.
    double dmax = 0;
    for (std::size_t i = 0; i < c.size(); ++i)
      dmax = std::max(dmax, std::abs(f1.config.y[i] - c.y[i]));
    EXPECT_GT(dmax, 1e-3) << alpha;
  }
}

// A run of `steps` steps at gdot = 1e-2 with a sample every 10: its end, every array of its
// sampler (the series and every contact histogram) and its statistics.
struct SampledRun {
  DynamicState end;
  ArrayMap sampler;
  long long near_evaluations = 0, takes = 0, builds = 0;
  long long ring_evaluations = 0;  // of the fast kernel with its scratch in a ring
};
SampledRun sampled_run(IntegratorParams p, const Configuration& c, double alpha, int steps) {
  p.gdot = 1e-2;
  HeunIntegrator h(p, c);
  Sampler smp(h.mobility(), p.gdot, alpha, ContactMeasurementOptions{});
  const long long rings = ring_evaluations();
  for (int s = 0; s < steps; ++s) h.step(s % 10 == 0 ? &smp : nullptr);
  SampledRun r;
  r.ring_evaluations = ring_evaluations() - rings;
  r.end = h.state();
  smp.save(r.sampler);
  r.near_evaluations = h.near_evaluations();
  r.takes = h.near_list().takes;
  r.builds = h.list_builds();
  return r;
}

void expect_same_run(const SampledRun& a, const SampledRun& b, const std::string& what) {
  EXPECT_TRUE(same_bits(a.end, b.end)) << what;
  ASSERT_EQ(a.sampler.size(), b.sampler.size()) << what;
  for (const auto& [key, values] : a.sampler)
    EXPECT_TRUE(same_bits(values, b.sampler.at(key))) << what << ": " << key;
}

// The near list (forces/near_list.hpp) changes no bit: runs with it off, as in runs, at a reach so
// small that it is taken nearly every step, and at one past the skin give the same trajectory,
// list builds at either stage included, and the same samples (the sampler takes its contacts from
// the near list where it is on: every series and histogram).
TEST(NearList, ChangesNoBitOfARun) {
  for (const double alpha : {0.0, 1.0, 4.0}) {
    const Configuration c = test::relaxed_configuration(alpha, 0.88, 64, 78);
    std::vector<SampledRun> runs;
    // Off, as in runs, fixed at 0.002 (taken nearly every step), fixed past the skin.
    for (const auto& [reach, steps] :
         {std::pair<double, double>{0.0, 0.0},
          {IntegratorParams{}.near_reach, IntegratorParams{}.near_steps},
          {0.002, 0.0},
          {0.5, 0.0}}) {
      IntegratorParams p;
      p.near_reach = reach;
      p.near_steps = steps;
      runs.push_back(sampled_run(p, c, alpha, 1000));
    }
    for (std::size_t k = 1; k < runs.size(); ++k)
      expect_same_run(runs[0], runs[k],
                      "alpha " + std::to_string(alpha) + ", run " + std::to_string(k));
    std::cout << "alpha " << alpha << ": evaluations over the near list (of 2000) as in runs "
              << runs[1].near_evaluations << ", 0.002 " << runs[2].near_evaluations << ", 0.5 "
              << runs[3].near_evaluations << "; taken at 0.002 " << runs[2].takes << " times\n";
    EXPECT_EQ(runs[0].near_evaluations, 0);
    EXPECT_GT(runs[1].near_evaluations, 1000) << alpha;
    EXPECT_GT(runs[2].takes, 900) << alpha;  // nearly every step
    EXPECT_GT(runs[3].near_evaluations, 1900) << alpha;
    EXPECT_GT(runs[0].end.list_ref.builds, 5);
  }
}

// The stages' passes run on slabs of particles from inside the force evaluations
// (IntegratorParams::slabs_above, ForcesDone) or after them: the same run to the bit, with
// list builds (and reorders) at both stages, over the near list and the whole list, with samples.
// N = 5000: several slabs per evaluation, and the kernel's records and sums in a ring of slots
// (PairWindow) at every stage.
TEST(HeunIntegrator, StagesInSlabsChangeNoBitOfARun) {
  for (const double alpha : {0.01, 4.0}) {
    const Configuration c = test::relaxed_configuration(alpha, 0.88, 5000, 79);
    IntegratorParams off, on;
    off.slabs_above = std::numeric_limits<std::size_t>::max();
    on.slabs_above = 0;
    const SampledRun a = sampled_run(off, c, alpha, 400), b = sampled_run(on, c, alpha, 400);
    expect_same_run(a, b, "alpha " + std::to_string(alpha));
    EXPECT_EQ(a.builds, b.builds);
    EXPECT_EQ(a.ring_evaluations, 0);
    EXPECT_EQ(b.ring_evaluations, 2 * 400) << "alpha " << alpha;
    EXPECT_GT(a.builds, 3) << "alpha " << alpha;
  }
}

// The passes read the mobilities by each particle's kind (at most two shapes) or from the
// per-particle arrays: the same run to the bit, bidisperse (two kinds) and monodisperse (one),
// with and without slabs. Three shapes have no kinds.
TEST(HeunIntegrator, MobilitiesByKindChangeNoBitOfARun) {
  for (const double alpha : {0.01, 4.0}) {
    const Configuration c = test::relaxed_configuration(alpha, 0.88, 600, 83);
    Configuration mono = c;
    for (std::size_t i = 0; i < c.size(); ++i) mono.R[i] = c.R[0], mono.A[i] = c.A[0];  // looser
    for (const Configuration* start : {&c, static_cast<const Configuration*>(&mono)}) {
      const Mobility m = Mobility::of(*start);
      ASSERT_TRUE(m.by_kind());
      std::size_t ones = 0;
      for (std::size_t i = 0; i < start->size(); ++i) {
        const std::int32_t k = m.kind[i];
        ones += k;
        ASSERT_TRUE(same_bits(m.kinds.inv_area[k], m.inv_area[i])) << i;
        ASSERT_TRUE(same_bits(m.kinds.inv_inertia_area[k], m.inv_inertia_area[i])) << i;
        ASSERT_TRUE(same_bits(m.kinds.anisotropy[k], m.anisotropy[i])) << i;
        ASSERT_EQ(start->R[i] == start->R[0] && start->A[i] == start->A[0], k == m.kind[0]) << i;
      }
      EXPECT_EQ(ones, start == &c ? c.size() / 2 : 0);
      for (const std::size_t above : {std::size_t(0), std::numeric_limits<std::size_t>::max()}) {
        IntegratorParams by_kind, each;
        by_kind.slabs_above = each.slabs_above = above;
        each.mobility_kinds = false;
        const SampledRun a = sampled_run(each, *start, alpha, 300);
        const SampledRun b = sampled_run(by_kind, *start, alpha, 300);
        expect_same_run(a, b, "alpha " + std::to_string(alpha));
      }
    }
  }
  Configuration three = test::relaxed_configuration(1.0, 0.85, 100, 5);
  three.R[7] *= 1.1;
  EXPECT_FALSE(Mobility::of(three).by_kind());
  EXPECT_TRUE(Mobility::of(Configuration{}).kind.empty());
}

// Pairs driven into contact from just beyond the near list's reach: disks of radius 0.5 in a row
// along x, B A ... C D, with A pushed right by B and C left by D (overlaps of 0.4 d), nothing
// sheared. The A-C gap closes at up to 0.02 per step. Each run is compared bit for bit, step by
// step, with one over the whole neighbour list, and every stage whose forces run over the near
// list is audited by brute force:
// - gap 0.21 at reach 0.2: A and C each move up to 0.2 in all, so a near list kept while only
//   one of them could have moved the reach (or kept without counting the motion at all) misses
//   their contact;
// - gap 0.015 at reach 0.014: the predictor of the first step already brings A and C into
//   contact, which only the stage-2 check, with the predictor's own motion, sees.
TEST(NearList, PairsDrivenTogetherFromJustBeyondItsReachAreNotMissed) {
  struct Case {
    double gap, reach;
    int steps;
  };
  for (const Case k : {Case{0.21, 0.2, 40}, Case{0.015, 0.014, 3}}) {
    Configuration c;
    c.resize(4);
    c.box.L = 20;
    c.R = {0.5, 0.5, 0.5, 0.5}, c.A = {0.0, 0.0, 0.0, 0.0};
    const double xa = 5.6, xc = xa + 1.0 + k.gap;
    c.x = {5.0, xa, xc, xc + 0.6}, c.y = {0.0, 0.0, 0.0, 0.0}, c.theta = {0, 0, 0, 0};
    for (std::size_t i = 0; i < 4; ++i) c.set_angle(i, 0.0);
    IntegratorParams p;
    p.gdot = 0;
    p.near_reach = k.reach;
    p.near_steps = 0;  // this reach exactly
    HeunIntegrator h(p, c);
    p.near_reach = 0;
    HeunIntegrator whole(p, c);
    ContactAudit a;
    h.set_stage_hook([&](const Configuration& cc, const NeighborList& nl, const NearList* near,
                         int) { audit(cc, nl, near, a); });
    bool touched = false;
    for (int s = 0; s < k.steps; ++s) {
      h.step();
      whole.step();
      ASSERT_TRUE(same_bits(h.state(), whole.state())) << "gap " << k.gap << ", step " << s;
      const Configuration& f = h.configuration();
      touched |= f.x[2] - f.x[1] < 1.0;
    }
    std::cout << "gap " << k.gap << ", reach " << k.reach << ": near list at " << a.near_stages
              << " of " << a.stages << " stages, taken " << h.near_list().takes << " times, "
              << a.near_touching << " touching pairs checked, " << a.near_missed << " missed\n";
    EXPECT_EQ(a.near_missed, 0);
    EXPECT_TRUE(touched) << "A and C never met: the case tests nothing";
    EXPECT_GT(h.near_list().takes, 0);
  }
}

// --- (d) observing does not perturb -------------------------------------------------------------

TEST(HeunObserver, MeasuringEveryStepLeavesTheTrajectoryBitwiseUnchanged) {
  const Configuration c = test::relaxed_configuration(1.0, 0.88, 64, 5);
  IntegratorParams p;
  p.gdot = 1e-2;
  HeunIntegrator plain(p, c);
  HeunIntegrator watched(p, c);
  Sampler smp(watched.mobility(), p.gdot, 1.0, ContactMeasurementOptions{});
  for (int s = 0; s < 1500; ++s) {
    plain.step();
    watched.step(&smp);
  }
  EXPECT_TRUE(same_bits(plain.state(), watched.state()));
  EXPECT_EQ(smp.series().rows(), 1500u);
  EXPECT_EQ(plain.list_builds(), watched.list_builds());
}

// --- (e) crossing and non-finite state ---------------------------------------------------------

// Six rods (alpha = 4, R = 0.5) in a big box; 0, 1, 2 and 4 far away from everything. Rod 3
// (horizontal, at y = 0.3) is carried by the flow towards rod 5 (at y = -0.3, leaning back at
// 2.1 rad); at gdot = 5 their relative velocity, gdot 0.6 = 3, is far above what the contact force
// can drive (1 / (d Area) ~ 0.2), and the finite barrier gives way: rod 5 turns towards the flow
// and rod 3 is pushed into it after a strain of ~6.
Configuration six_rods() {
  Configuration c;
  c.resize(6);
  c.box.L = 40;
  for (std::size_t i = 0; i < 6; ++i) c.R[i] = 0.5, c.A[i] = 2.0;
  c.x = {30, 30, 5, 9, 5, 14.5};
  c.y = {15, -15, 15, 0.3, -15, -0.3};
  c.theta.assign(6, 0.0);
  for (std::size_t i = 0; i < 6; ++i) c.set_angle(i, i == 5 ? 2.1 : 0.0);
  return c;
}

TEST(HeunCrossing, RodsPushedThroughEachOtherStopTheRunNamingPairStepAndStrain) {
  IntegratorParams p;
  p.gdot = 5.0;
  HeunIntegrator h(p, six_rods());
  bool thrown = false;
  for (int s = 0; s < 500 && !thrown; ++s) {
    try {
      h.step();
    } catch (const RunError& e) {
      thrown = true;
      const std::string m = e.what();
      std::cout << m << "\n";
      EXPECT_TRUE(mentions(m, 3)) << m;
      EXPECT_TRUE(mentions(m, 5)) << m;
      EXPECT_FALSE(mentions(m, 0) || mentions(m, 4)) << m;
      EXPECT_NE(m.find("cross"), std::string::npos) << m;
      EXPECT_EQ(e.step(), h.steps());
      EXPECT_EQ(e.strain(), h.strain());
      EXPECT_GT(e.step(), 0);
      EXPECT_EQ(number_after(m, "step "), double(e.step())) << m;
      EXPECT_NEAR(number_after(m, "strain "), e.strain(), 1e-12) << m;
    }
  }
  EXPECT_TRUE(thrown) << "rods were pushed through each other without an error";
  // Nothing non-finite leaked into the state.
  for (std::size_t i = 0; i < 6; ++i) EXPECT_TRUE(std::isfinite(h.configuration().x[i]));
}

TEST(HeunCrossing, ACrossedStartIsRefusedAtTheFirstStep) {
  Configuration c = six_rods();
  c.x[5] = 9.5, c.y[5] = 0.6;  // rod 5 vertical through the middle of rod 3: an X
  c.set_angle(5, 0.5 * kPi);
  IntegratorParams p;
  p.gdot = 1e-3;
  HeunIntegrator h(p, c, 1.25, 40);
  try {
    h.step();
    FAIL() << "crossed spines were not detected";
  } catch (const RunError& e) {
    const std::string m = e.what();
    EXPECT_TRUE(mentions(m, 3) && mentions(m, 5)) << m;
    EXPECT_EQ(e.step(), 40);
    EXPECT_EQ(e.strain(), 1.25);
    EXPECT_EQ(number_after(m, "step "), 40.0) << m;
    EXPECT_EQ(number_after(m, "strain "), 1.25) << m;
  }
}

class NonFinite : public ::testing::TestWithParam<int> {};

TEST_P(NonFinite, StateIsRefusedAtTheNextStepNamingTheParticle) {
  const int which = GetParam();  // 0: x, 1: y, 2: ux, 3: inf in uy
  const Configuration c = test::relaxed_configuration(1.0, 0.85, 64, 9);
  IntegratorParams p;
  p.gdot = 1e-2;
  HeunIntegrator h0(p, c);
  for (int s = 0; s < 10; ++s) h0.step();
  DynamicState st = h0.state();
  const std::size_t bad = 37;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (which == 0) st.config.x[bad] = nan;
  if (which == 1) st.config.y[bad] = nan;
  if (which == 2) st.config.ux[bad] = nan;
  if (which == 3) st.config.uy[bad] = std::numeric_limits<double>::infinity();
  HeunIntegrator h(p, st);
  try {
    h.step();
    FAIL() << "a non-finite state was integrated silently";
  } catch (const RunError& e) {
    const std::string m = e.what();
    // Named by its label: index `bad` of the state is the user's particle st.order[bad].
    ASSERT_EQ(st.order.size(), c.size());
    EXPECT_TRUE(mentions(m, long(st.order[bad]))) << m;
    EXPECT_NE(m.find("non-finite"), std::string::npos) << m;
    // Caught at the first stage, before the force kernel spreads it to the neighbours (which
    // would then be named instead).
    EXPECT_NE(m.find("stage 1"), std::string::npos) << m;
    EXPECT_EQ(e.step(), 10);
    EXPECT_EQ(number_after(m, "step "), 10.0) << m;
  }
}

INSTANTIATE_TEST_SUITE_P(Fields, NonFinite, ::testing::Values(0, 1, 2, 3));

// --- (f) the stages ---------------------------------------------------------------------------

TEST(HeunStages, SecondStageIsTheUnwrappedPredictorAndTheStepIsHeun) {
  const Configuration c0 = test::relaxed_configuration(1.0, 0.86, smallest_n(1.0, 0.86) + 6, 13);
  IntegratorParams p;
  p.gdot = 0.05;
  HeunIntegrator h(p, c0);
  const std::size_t n = c0.size();
  const double dt = p.dt, gdot = p.gdot;
  // Own rates: dr/dt = gdot y xhat + F / Area, dtheta/dt = -gdot (1 - e cos 2th)/2 + tau/(I Area).
  auto rates = [&](const Configuration& c, const NeighborList& nl, std::vector<double>& vx,
                   std::vector<double>& vy, std::vector<double>& w) {
    ForceResult f;
    compute_forces(c, nl, p.kernel, Extras::No, f);
    vx.resize(n), vy.resize(n), w.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Shape s = c.shape(i);
      const double e = s.inertia_difference() / s.inertia_sum();
      const double c2 = c.ux[i] * c.ux[i] - c.uy[i] * c.uy[i];
      vx[i] = gdot * c.y[i] + f.fx[i] / s.area();
      vy[i] = f.fy[i] / s.area();
      w[i] = -0.5 * gdot * (1 - e * c2) + f.tau[i] / (s.inertia_sum() * s.area());
    }
  };
  Configuration start;
  std::vector<double> v1x, v1y, w1, v2x, v2y, w2;
  long long stage2 = 0, unwrapped = 0;
  double worst_pred = 0;
  h.set_stage_hook([&](const Configuration& c, const NeighborList& nl, const NearList*, int stage) {
    if (stage == 1) {
      EXPECT_EQ(&c, &h.configuration());
      start = c;
      rates(c, nl, v1x, v1y, w1);
      return;
    }
    ++stage2;
    Box b = start.box;
    b.advance_strain(gdot * dt);
    EXPECT_EQ(c.box.gamma, b.gamma);
    EXPECT_EQ(c.box.L, b.L);
    bool outside = false;
    for (std::size_t i = 0; i < n; ++i) {
      // x* = x + dt k1 (rates independently computed: agreement to rounding, 1e-13 absolute)
      worst_pred = std::max({worst_pred, std::abs(c.x[i] - (start.x[i] + dt * v1x[i])),
                             std::abs(c.y[i] - (start.y[i] + dt * v1y[i]))});
      const double th = std::atan2(start.uy[i], start.ux[i]) + dt * w1[i];
      EXPECT_NEAR(c.ux[i], std::cos(th), 1e-13);
      EXPECT_NEAR(c.uy[i], std::sin(th), 1e-13);
      if (c.x[i] < 0 || c.x[i] >= c.box.L || c.y[i] < -0.5 * c.box.L || c.y[i] >= 0.5 * c.box.L)
        outside = true;
    }
    if (outside) ++unwrapped;
    rates(c, nl, v2x, v2y, w2);
  });
  long long checked = 0;
  for (int s = 0; s < 3000; ++s) {
    h.step();
    // x_new = wrap(x + dt (k1 + k2)/2) with gamma_new.
    const Configuration& c = h.configuration();
    for (std::size_t i = 0; i < n; ++i) {
      double x = start.x[i] + 0.5 * dt * (v1x[i] + v2x[i]);
      double y = start.y[i] + 0.5 * dt * (v1y[i] + v2y[i]);
      double dx = c.x[i] - x, dy = c.y[i] - y;
      // Undo the wrap: a multiple of L in y with the matching gamma_new L shift in x, and a
      // multiple of L in x.
      const double k = std::round(dy / c.box.L);
      dy -= k * c.box.L;
      dx -= k * c.box.gamma * c.box.L;
      if (k != 0) ++checked;
      dx -= c.box.L * std::round(dx / c.box.L);
      ASSERT_NEAR(dx, 0.0, 1e-12) << "step " << s << " particle " << i;
      ASSERT_NEAR(dy, 0.0, 1e-12) << "step " << s << " particle " << i;
      ASSERT_GE(c.y[i], -0.5 * c.box.L);
      ASSERT_LT(c.y[i], 0.5 * c.box.L);
      ASSERT_GE(c.x[i], 0.0);
      ASSERT_LT(c.x[i], c.box.L);
      const double th = std::atan2(start.uy[i], start.ux[i]) + 0.5 * dt * (w1[i] + w2[i]);
      ASSERT_NEAR(c.ux[i], std::cos(th), 1e-13);
      ASSERT_NEAR(c.uy[i], std::sin(th), 1e-13);
      ASSERT_NEAR(c.theta[i] - start.theta[i], 0.5 * dt * (w1[i] + w2[i]), 1e-13);
    }
  }
  std::cout << stage2 << " second stages, " << unwrapped
            << " with a predictor outside the central cell, " << checked
            << " Lees-Edwards wraps of a particle checked; max |x* - (x + dt k1)| = " << worst_pred
            << "\n";
  EXPECT_EQ(stage2, 3000);
  EXPECT_LT(worst_pred, 1e-12);
  EXPECT_GT(unwrapped, 0);  // the unwrapped predictor was exercised
  EXPECT_GT(checked, 0);    // and so was the final Lees-Edwards wrap
}

// Rotations beyond the small-angle polynomial's range (0.05 a stage) are redone exactly at both
// stages, the second from the predictor's spins recomputed after the pass has rotated its spines
// on. Isolated rods on the line y = 0 of a fast host flow do not move and never touch; each spins
// by Heun on dtheta/dt = -gdot (1 - e cos 2theta)/2, computed here with cos and sin. At these
// angles (0.4 to 1 rad a stage) the polynomial alone would be off by up to ~1e-8.
TEST(HeunStages, RotationsBeyondThePolynomialAreRedoneExactlyAtBothStages) {
  Configuration c = make_bidisperse(8, 2.0, 0.02, 1.4);
  const std::size_t n = c.size();
  for (std::size_t k = 0; k < n; ++k) {
    c.x[k] = (double(k) + 0.5) * c.box.L / double(n);
    c.y[k] = 0.0;
    c.set_angle(k, 0.1 + 0.7 * double(k));
  }
  IntegratorParams p;
  p.gdot = 50;
  p.near_reach = 0;
  HeunIntegrator h(p, c);
  const double dt = p.dt, gdot = p.gdot;
  auto spin = [&](std::size_t i, double th) {
    return -0.5 * gdot * (1 - c.shape(i).anisotropy() * std::cos(2 * th));
  };
  std::vector<double> th(n), th1(n);
  for (std::size_t i = 0; i < n; ++i) th[i] = c.theta[i];
  double worst_pred = 0, worst = 0, least_angle = 1e300;
  h.set_stage_hook([&](const Configuration& s, const NeighborList&, const NearList*, int stage) {
    if (stage != 2) return;
    for (std::size_t i = 0; i < n; ++i) {
      th1[i] = th[i] + dt * spin(i, th[i]);
      least_angle = std::min(least_angle, std::abs(th1[i] - th[i]));
      worst_pred = std::max(
          {worst_pred, std::abs(s.ux[i] - std::cos(th1[i])), std::abs(s.uy[i] - std::sin(th1[i]))});
    }
  });
  for (int step = 0; step < 100; ++step) {
    h.step();
    const Configuration& s = h.configuration();
    for (std::size_t i = 0; i < n; ++i) {
      const double dth = 0.5 * dt * (spin(i, th[i]) + spin(i, th1[i]));
      least_angle = std::min(least_angle, std::abs(dth));
      th[i] += dth;
      worst = std::max({worst, std::abs(s.ux[i] - std::cos(th[i])),
                        std::abs(s.uy[i] - std::sin(th[i])), std::abs(s.theta[i] - th[i])});
      ASSERT_EQ(s.y[i], 0.0);
    }
  }
  std::cout << "least angle of a stage " << least_angle << "; max error of the predictor's spines "
            << worst_pred << ", of the step's spines and angles " << worst << "\n";
  EXPECT_GT(least_angle, 0.05);  // every rotation took the exact path
  EXPECT_LT(worst_pred, 1e-12);
  EXPECT_LT(worst, 1e-11);
}
}  // namespace
}  // namespace sphero
