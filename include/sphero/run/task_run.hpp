#pragma once
// One task from start to finish: placement, start-up relaxation, shearing with sampling.
// Its whole state (RunState) can be saved and restored so that the restored run continues bit for
// bit; the checkpoint and the sweep driver go through exactly this. No random numbers are drawn
// after the initial placement, so there is no generator state to carry.
#include <functional>
#include <memory>

#include "sphero/core/array_map.hpp"
#include "sphero/dynamics/heun_integrator.hpp"
#include "sphero/dynamics/initial_state.hpp"
#include "sphero/measure/sampler.hpp"
#include "sphero/run/task_params.hpp"

namespace sphero {

struct RunState {
  DynamicState dyn;
  ArrayMap measurements;  // the sampler's accumulated state
  RelaxReport relax;
};

class TaskRun {
 public:
  // A fresh start: random placement from the seed, then the start-up relaxation. `stop` is
  // asked during the relaxation (see RelaxParams::stop: sphero::Interrupted).
  explicit TaskRun(const TaskParams& p, std::function<bool()> stop = {});
  // Starts shearing from a given configuration (relaxed first, as a fresh start is).
  TaskRun(const TaskParams& p, const Configuration& start, std::function<bool()> stop = {});
  // Continues a saved run exactly.
  TaskRun(const TaskParams& p, const RunState& saved);

  // Runs up to max_steps steps (fewer at the end of the task); returns the steps done.
  long long advance(long long max_steps);
  bool finished() const { return integ_->steps() >= p_.total_steps(); }

  RunState state() const;
  const TaskParams& params() const { return p_; }
  const HeunIntegrator& integrator() const { return *integ_; }
  const Sampler& sampler() const { return *sampler_; }
  const RelaxReport& relax_report() const { return relax_; }

 private:
  void start(Configuration c, std::function<bool()> stop);

  TaskParams p_;
  RelaxReport relax_;
  std::unique_ptr<HeunIntegrator> integ_;
  std::unique_ptr<Sampler> sampler_;
};

IntegratorParams integrator_params(const TaskParams& p);
ContactMeasurementOptions contact_options(const TaskParams& p);

}  // namespace sphero
