#include "sphero/dynamics/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <vector>

#include "sphero/core/error.hpp"
#include "sphero/core/random.hpp"
#include "sphero/dynamics/equations_of_motion.hpp"
#include "sphero/dynamics/heun_integrator.hpp"
#include "sphero/forces/contact.hpp"
#include "sphero/forces/force_field.hpp"
#include "sphero/geometry/neighbor_list.hpp"
#include "sphero/geometry/spine_geometry.hpp"

namespace sphero {

Configuration random_placement(const PlacementParams& p) {
  Configuration c = make_bidisperse(p.N, p.alpha, p.phi, p.size_ratio);
  Random rng(p.seed);
  const double L = c.box.L;
  // Uniform grid of buckets for the crossing test (spines within 2 A_max of each other).
  const double reach = 2.0 * c.max_A();
  long long tries = 0;
  for (std::size_t i = 0; i < p.N; ++i) {
    for (;;) {
      if (++tries > p.max_tries) {
        std::ostringstream m;
        m << "initial placement: gave up after " << p.max_tries << " tries with " << i << " of "
          << p.N << " particles placed without crossing spines: phi = " << p.phi
          << " is too high for random placement at alpha = " << p.alpha;
        throw Error(m.str());
      }
      c.x[i] = rng.uniform(0.0, L);
      c.y[i] = rng.uniform(-0.5 * L, 0.5 * L);
      c.set_angle(i, rng.uniform(-0.5 * kPi, 0.5 * kPi));
      bool ok = true;
      for (std::size_t j = 0; j < i && ok; ++j) {
        double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
        c.box.nearest_image(dx, dy);
        if (dx * dx + dy * dy > reach * reach && reach > 0) continue;
        const ClosestPoints cp =
            closest_points({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]});
        ok = !cp.crossed;
      }
      if (ok) break;
    }
  }
  return c;
}

namespace {

// The forces of the start-up relaxation: the contact law, except that a deep pair (r < d/2) has
// its force and torques scaled by d / (2 r), the gradient of a barrier that diverges as r -> 0:
// for r < d/2 the pair energy becomes r/(2d) - 1/8 - (1/2) ln(2r/d), which joins the contact
// law's (1/2)(1 - r/d)^2 at r = d/2 with the same value and slope. Capping each particle's motion
// keeps a single step from crossing spines, but under the contact law's finite barrier the other
// contacts of a pair can still press it together step after step: its r shrinks geometrically
// towards 0 (seen in 12 of 100 random starts at alpha = 4, phi = 0.905, N = 1024), and the
// relaxation ends in touching spines or gives up. With the diverging barrier the pair's own
// repulsion wins once r is small enough. Pairs with r >= d/2 keep the exact contact law, and the
// relaxation stops at min r/d >= target (0.5 by default). Only pairs whose two particles both
// have a contact that deep are evaluated a second time (by the contact law, on top of the fast
// kernel).
void relaxation_forces(const Configuration& c, const NeighborList& nl, ForceResult& f) {
  compute_forces(c, nl, KernelKind::Fast, Extras::Gaps, f);
  if (f.crossed()) return;
  const std::vector<std::int32_t>& first = nl.first();
  const std::vector<std::int32_t>& second = nl.second();
  for (std::size_t k = 0; k < nl.size(); ++k) {
    const std::size_t i = std::size_t(first[k]), j = std::size_t(second[k]);
    const double half_d = 0.5 * (c.R[i] + c.R[j]);
    if (!(f.min_gap[i] < half_d && f.min_gap[j] < half_d)) continue;
    double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
    c.box.nearest_image(dx, dy);
    Contact ct;
    if (evaluate_contact({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}, c.R[i],
                         c.R[j], ct) != ContactStatus::Touching ||
        !(ct.r < half_d))
      continue;
    const double extra = half_d / ct.r - 1.0;
    f.fx[i] += extra * ct.fx;
    f.fy[i] += extra * ct.fy;
    f.fx[j] -= extra * ct.fx;
    f.fy[j] -= extra * ct.fy;
    f.tau[i] += extra * ct.torque_i;
    f.tau[j] += extra * ct.torque_j;
  }
}

}  // namespace

RelaxReport startup_relaxation(Configuration& c, const RelaxParams& p) {
  RelaxReport rep;
  const std::size_t n = c.size();
  const Mobility mob = Mobility::of(c);
  NeighborList nl(p.skin);
  nl.build(c, 0.0);
  std::vector<double> dnx(n, 0.0), dny(n, 0.0);
  ForceResult f;
  Configuration trial = c;
  std::vector<double> tdnx(n), tdny(n);
  double cap = p.max_motion;
  relaxation_forces(c, nl, f);
  if (f.crossed()) {
    std::ostringstream m;
    m << "start-up relaxation: the initial configuration has crossed spines (particles "
      << f.crossed_i << " and " << f.crossed_j << ")";
    throw Error(m.str());
  }
  while (rep.steps < p.max_steps) {
    if (p.stop && rep.steps % 64 == 0 && p.stop()) throw Interrupted("start-up relaxation");
    rep.min_r_over_d = f.contacts > 0 ? f.min_r_over_d : 1.0;
    if (rep.min_r_over_d >= p.target_r_over_d) {
      rep.reached = true;
      break;
    }
    // Capped overdamped step without shear.
    for (std::size_t i = 0; i < n; ++i) {
      double dx = p.dt * f.fx[i] * mob.inv_area[i], dy = p.dt * f.fy[i] * mob.inv_area[i];
      double dth = p.dt * f.tau[i] * mob.inv_inertia_area[i];
      // The spine distance of a pair changes by at most m_i + m_j (m = centre displacement plus
      // tip sweep); capping m_i at a quarter of particle i's smallest contact gap keeps every
      // touching pair at more than half its gap, so no step can cross spines.
      const double motion = std::sqrt(dx * dx + dy * dy) + c.A[i] * std::abs(dth);
      const double cap_i = std::min(cap, 0.25 * f.min_gap[i]);
      if (motion > cap_i) {
        const double k = cap_i / motion;
        dx *= k, dy *= k, dth *= k;
      }
      trial.x[i] = c.x[i] + dx;
      trial.y[i] = c.y[i] + dy;
      trial.ux[i] = c.ux[i], trial.uy[i] = c.uy[i];
      rotate_unit(trial.ux[i], trial.uy[i], dth);
      trial.theta[i] = c.theta[i] + dth;
      tdnx[i] = dnx[i] + dx;
      tdny[i] = dny[i] + dy;
    }
    bool rebuilt = false;
    if (nl.needs_rebuild(trial, tdnx, tdny, 0.0)) {
      trial.wrap_all();
      nl.build(trial, 0.0);
      rebuilt = true;
    }
    relaxation_forces(trial, nl, f);
    if (f.crossed()) {
      // Undo: restore the list for c and retry with a smaller cap.
      if (++rep.halvings > 200) throw Error("start-up relaxation: cannot avoid crossing spines");
      cap *= 0.5;
      nl.build(c, 0.0);
      std::fill(dnx.begin(), dnx.end(), 0.0);
      std::fill(dny.begin(), dny.end(), 0.0);
      relaxation_forces(c, nl, f);
      continue;
    }
    std::swap(c, trial);
    if (rebuilt) {
      std::fill(dnx.begin(), dnx.end(), 0.0);
      std::fill(dny.begin(), dny.end(), 0.0);
    } else {
      std::swap(dnx, tdnx);
      std::swap(dny, tdny);
    }
    ++rep.steps;
    cap = std::min(p.max_motion, cap * 1.1);
  }
  c.wrap_all();
  return rep;
}

}  // namespace sphero
