#include "sphero/run/task_run.hpp"

#include <algorithm>
#include <utility>

namespace sphero {

IntegratorParams integrator_params(const TaskParams& p) {
  IntegratorParams ip;
  ip.gdot = p.gdot;
  ip.dt = p.dt;
  ip.skin = p.skin;
  ip.kernel = KernelKind::Fast;
  return ip;
}

ContactMeasurementOptions contact_options(const TaskParams& p) {
  ContactMeasurementOptions o;
  o.side_weight = p.side_weight;
  o.cap_bins = p.cap_bins;
  o.flat_bins = p.flat_bins;
  o.theta_bins = p.theta_bins;
  o.block_samples = std::size_t(p.block_samples);
  return o;
}

namespace {
RelaxParams relax_params(const TaskParams& p) {
  RelaxParams r;
  r.dt = p.dt;
  r.max_motion = p.relax_max_motion;
  r.target_r_over_d = p.relax_target;
  r.max_steps = p.relax_max_steps;
  r.skin = p.skin;
  return r;
}
}  // namespace

TaskRun::TaskRun(const TaskParams& p, std::function<bool()> stop) : p_(p) {
  p_.validate();
  p_.validate_box();
  PlacementParams pp;
  pp.N = std::size_t(p.N);
  pp.alpha = p.alpha;
  pp.phi = p.phi;
  pp.size_ratio = p.size_ratio;
  pp.seed = p.seed;
  start(random_placement(pp), std::move(stop));
}

TaskRun::TaskRun(const TaskParams& p, const Configuration& c, std::function<bool()> stop) : p_(p) {
  p_.validate();
  start(c, std::move(stop));
}

void TaskRun::start(Configuration c, std::function<bool()> stop) {
  RelaxParams rp = relax_params(p_);
  rp.stop = std::move(stop);
  relax_ = startup_relaxation(c, rp);
  integ_ = std::make_unique<HeunIntegrator>(integrator_params(p_), c);
  sampler_ = std::make_unique<Sampler>(integ_->mobility(), p_.gdot, p_.alpha, contact_options(p_));
}

TaskRun::TaskRun(const TaskParams& p, const RunState& s) : p_(p), relax_(s.relax) {
  p_.validate();
  integ_ = std::make_unique<HeunIntegrator>(integrator_params(p_), s.dyn);
  sampler_ = std::make_unique<Sampler>(integ_->mobility(), p_.gdot, p_.alpha, contact_options(p_));
  sampler_->load(s.measurements);
}

long long TaskRun::advance(long long max_steps) {
  const long long end = std::min(p_.total_steps(), integ_->steps() + std::max(0LL, max_steps));
  const long long begin = integ_->steps();
  while (integ_->steps() < end)
    integ_->step(p_.is_sample_step(integ_->steps()) ? sampler_.get() : nullptr);
  return integ_->steps() - begin;
}

RunState TaskRun::state() const {
  RunState s;
  s.dyn = integ_->state();
  sampler_->save(s.measurements);
  s.relax = relax_;
  return s;
}

}  // namespace sphero
