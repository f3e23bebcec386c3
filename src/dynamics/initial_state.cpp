#include "sphero/dynamics/initial_state.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sphero/core/error.hpp"
#include "sphero/core/random.hpp"
#include "sphero/dynamics/equations_of_motion.hpp"
#include "sphero/dynamics/heun_integrator.hpp"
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
  compute_forces(c, nl, KernelKind::Fast, Extras::Yes, f);
  if (f.crossed()) {
    std::ostringstream m;
    m << "start-up relaxation: the initial configuration has crossed spines (particles "
      << f.crossed_i << " and " << f.crossed_j << ")";
    throw Error(m.str());
  }
  while (rep.steps < p.max_steps) {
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
    compute_forces(trial, nl, KernelKind::Fast, Extras::Yes, f);
    if (f.crossed()) {
      // Undo: restore the list for c and retry with a smaller cap.
      if (++rep.halvings > 200) throw Error("start-up relaxation: cannot avoid crossing spines");
      cap *= 0.5;
      nl.build(c, 0.0);
      std::fill(dnx.begin(), dnx.end(), 0.0);
      std::fill(dny.begin(), dny.end(), 0.0);
      compute_forces(c, nl, KernelKind::Fast, Extras::Yes, f);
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
