#pragma once
// The expected cost of a task, shared by the dry-run table and the scheduler (longest expected
// first): the shearing steps times N, at a measured speed. Start-up relaxation (typically a few
// thousand steps, under 0.1% of a production run) and samples (about 300 us each at N = 1024, one
// per 0.01 strain) are left out.
#include "sphero/run/task_params.hpp"

namespace sphero {

// N x total_steps(), as a double (it can pass 2^63).
inline double particle_steps(const TaskParams& p) {
  return double(p.N) * double(p.total_steps());
}

// Expected wall seconds of the task on one core at `ns_per_particle_step`.
inline double estimated_seconds(const TaskParams& p, double ns_per_particle_step) {
  return particle_steps(p) * ns_per_particle_step * 1e-9;
}

}  // namespace sphero
