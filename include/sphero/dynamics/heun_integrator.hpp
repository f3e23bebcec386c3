#pragma once
// Two-stage Heun integration of the overdamped equations of motion under Lees-Edwards shear:
//   k1 at (x, gamma); predictor x* = x + dt k1 (not wrapped: wrapping would jump its affine
//   velocity by gdot L); k2 at (x*, gamma + gdot dt); x_new = x + dt (k1 + k2)/2; then wrap.
// Spines rotate by the step's angle; their unit vectors are renormalised each step.
// The neighbour list is checked before each of the two force evaluations. The forces are
// evaluated over the near list (forces/near_list.hpp) while it holds, taken at the first stage
// when it does not: the same bits as over the whole neighbour list, over fewer pairs. Above
// IntegratorParams::slabs_above particles each stage's pass over the particles runs on each slab
// of them as the force evaluation finishes it (ForcesDone, forces/force_field.hpp), while its
// data are in cache; the evaluation then keeps its scratch in a ring of slots, by the window of
// the list it runs over (PairWindow: worked out after each build and take).
//
// Particle order. The arrays are kept in an internal order, sorted along the cell grid
// (geometry/particle_order.hpp) at the start and at every neighbour-list build (at either stage;
// most builds come at the predictor, which is checked first after the bound grows past the skin);
// `order` maps an internal index to the user's particle label. The order is part of the state.
// configuration() and observers see the internal order; user_configuration() and every message that
// names a particle use the user's labels.
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "sphero/dynamics/equations_of_motion.hpp"
#include "sphero/forces/force_field.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/geometry/neighbor_list.hpp"

namespace sphero {

struct IntegratorParams {
  double gdot = 1e-4;  // strain rate
  double dt = 0.02;    // time step
  double skin = 0.3;   // neighbour-list skin (length units)
  // How far beyond touching the near list reaches at least (length units); <= 0: forces over
  // the whole neighbour list. Each take reaches near_steps times the largest motion of a particle
  // in the last step if that is more (so that a list lasts about near_steps / 2 steps), up to
  // half the skin (0: always near_reach). Changes no bit of a run, only its speed: a smaller
  // reach is fewer pairs, taken more often.
  double near_reach = 0.005;
  double near_steps = 20;
  // Above how many particles each stage's pass over the particles (rates, predictor or
  // corrector, rotation, the motions) runs on each slab of them as soon as the force evaluation
  // has finished it, while its data are in cache (ForcesDone, force_field.hpp, where the default
  // was measured), instead of after the evaluation. The same bits either way.
  std::size_t slabs_above = ForcesDone::kDefaultAbove;
  // Whether those passes read each particle's mobilities by its shape's kind where there are at
  // most two shapes (Mobility::kind: 4 bytes per particle streamed instead of 24) or
  // from the per-particle arrays. The same bits either way.
  bool mobility_kinds = true;
  KernelKind kernel = KernelKind::Fast;
  // When particles are sorted along the cell grid: never, at the start and at every list build
  // (runs), or in addition at every step with a list build forced there (tests).
  enum class Reorder { Off, AtRebuilds, EveryStep } reorder = Reorder::AtRebuilds;
};

// Everything that exact continuation needs (besides the parameters).
struct DynamicState {
  Configuration config;
  double strain = 0;  // total strain, kept apart from the wrapped box.gamma
  long long step = 0;
  std::vector<double> dnx, dny;      // non-affine displacement since the last list build
  NeighborList::Reference list_ref;  // what the current list was built from
  std::vector<std::int32_t> order;   // internal index -> user label (empty: the identity)
};

// Wall-clock seconds of the parts of the steps taken while a StepTimes is attached (benchmark).
struct StepTimes {
  double forces1 = 0, forces2 = 0;  // the two force evaluations
  double on = 0;                    // O(N): rates, predictor, corrector, rotation, wrap, list bound
  double lists = 0;                 // list builds, reorders and their finiteness checks
  long long steps = 0;
};

// Sees the configuration a step starts from, with the forces and rates that step uses, in the
// integrator's internal order (a measurement must not depend on labels; tested), the neighbour
// list and, where it is on, the near list (it then holds every touching pair of c, in the list's
// order; nullptr where it is off).
class StepObserver {
 public:
  virtual ~StepObserver() = default;
  virtual void observe(const Configuration& c, const NeighborList& nl, const NearList* near,
                       const ForceResult& f, const Rates& r, double strain, long long step) = 0;
};

class HeunIntegrator {
 public:
  // Starts from a configuration (builds the neighbour list).
  HeunIntegrator(const IntegratorParams& p, const Configuration& initial, double strain = 0,
                 long long step = 0);
  // Continues exactly from a saved state.
  HeunIntegrator(const IntegratorParams& p, const DynamicState& saved);

  // One step. With an observer, the first-stage forces carry the extras (energy, virial) and
  // the observer sees them before the step moves anything.
  void step(StepObserver* obs = nullptr);

  DynamicState state() const;
  // Internal order (what observers see).
  const Configuration& configuration() const { return cfg_; }
  // The same in the user's labels.
  Configuration user_configuration() const;
  const std::vector<std::int32_t>& order() const { return order_; }
  long long reorders() const { return reorders_; }  // since construction (statistics)
  const NeighborList& neighbor_list() const { return nl_; }
  const Mobility& mobility() const { return mob_; }
  const IntegratorParams& params() const { return p_; }
  double strain() const { return strain_; }
  long long steps() const { return step_; }
  long long list_builds() const { return nl_.builds(); }
  const NearList& near_list() const { return near_; }
  // Force evaluations over the near list since construction (statistics, tests).
  long long near_evaluations() const { return near_evaluations_; }
  // The two largest motions since the list's build (NeighborList's m_i) that the last step's
  // list checks saw: at the predictor, and at its end (for the next step's first check).
  TopTwo predictor_motions() const { return predictor_motions_; }
  TopTwo step_motions() const { return next_motion_; }

  // Test hook: called before each force evaluation with the stage's configuration (1 or 2), the
  // neighbour list and, where the stage's forces run over it, the near list (else nullptr).
  using StageHook = std::function<void(const Configuration&, const NeighborList&,
                                       const NearList* near, int stage)>;
  void set_stage_hook(StageHook h) { hook_ = std::move(h); }
  // Benchmark hook: adds the time of each part of every step to *t (nullptr: off).
  void set_step_times(StepTimes* t) { times_ = t; }

 private:
  void init_workspace();
  void reorder(const Configuration& by);
  void list_built();
  void near_taken();
  void predicted_displacements();
  double near_reach() const;
  void check_finite_for_build(const Configuration& c, const std::vector<double>& dnx,
                              const std::vector<double>& dny, int stage) const;
  void check_forces(const ForceResult& f, int stage) const;
  [[noreturn]] void nonfinite_error(const Configuration& c, const std::vector<double>& dnx,
                                    const std::vector<double>& dny, const Rates& k,
                                    int stage) const;

  IntegratorParams p_;
  Configuration cfg_, pred_;
  Mobility mob_;
  NeighborList nl_;
  double strain_ = 0;
  long long step_ = 0;
  std::vector<double> dnx_, dny_, pdnx_, pdny_;
  std::vector<double> motion_;
  std::vector<std::int32_t> order_;
  long long reorders_ = 0;
  // The two largest motions of the state for the first stage's list check, computed by the
  // previous step's corrector loop (not valid after construction).
  bool have_motion_ = false;
  TopTwo next_motion_;
  TopTwo predictor_motions_;
  NearList near_;
  PairWindow nl_window_, near_window_;  // of the lists as they are
  long long near_evaluations_ = 0;
  double last_step_motion_ = 0;  // the largest motion of a particle in the last step
  // The stage-1 forces; the stage-2 forces are whole only below slabs_above (SlabSums): above,
  // the corrector's pass reads each slab's from the arrays' start.
  ForceResult f1_, f2_;
  Rates k1_, k2_;
  StageHook hook_;
  StepTimes* times_ = nullptr;
};

// Rotates every (ux, uy) by its angle a into (ox, oy), branch-free with the polynomial below so
// the loop vectorises; the rare angles beyond its range are redone with sin/cos afterwards.
void rotate_all(const double* ux, const double* uy, const double* a, double* ox, double* oy,
                std::size_t n);

// Rotates (ux, uy) by angle a: a Taylor polynomial for |a| < 0.05 (no libm call in the common
// case; the first omitted terms are below 1e-22), then one Newton step towards |u| = 1, which keeps
// rounding from accumulating over 10^8 steps.
inline void rotate_unit(double& ux, double& uy, double a) {
  double s, c;
  if (std::abs(a) < 0.05) {
    const double a2 = a * a;
    constexpr double k6 = 1.0 / 6, k20 = 1.0 / 20, k42 = 1.0 / 42, k72 = 1.0 / 72;
    constexpr double k2 = 0.5, k12 = 1.0 / 12, k30 = 1.0 / 30, k56 = 1.0 / 56, k90 = 1.0 / 90;
    s = a * (1 - a2 * k6 * (1 - a2 * k20 * (1 - a2 * k42 * (1 - a2 * k72))));
    c = 1 - a2 * k2 * (1 - a2 * k12 * (1 - a2 * k30 * (1 - a2 * k56 * (1 - a2 * k90))));
  } else {
    s = std::sin(a);
    c = std::cos(a);
  }
  const double x = c * ux - s * uy, y = s * ux + c * uy;
  const double fix = 0.5 * (3.0 - (x * x + y * y));
  ux = x * fix;
  uy = y * fix;
}

}  // namespace sphero
