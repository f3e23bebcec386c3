#pragma once
// The task table a sweep's -dry_run prints: one row per task (key, alpha, phi, gdot, seed,
// strain, steps, particle-steps, estimated hours on one core), then totals (tasks, particle-steps,
// core-hours, the longest task) and the expected wall time the scheduler computed. Plain
// fixed-width text, for a terminal or a log.
#include <string>
#include <vector>

#include "sphero/sweep/sweep_plan.hpp"

namespace sphero {

struct DryRunEstimate {
  double ns_per_particle_step = 0;  // speed assumed for every task
  std::string speed_source;         // where the speed comes from ("speed probe: ..."), may be empty
  double expected_wall_seconds = -1;  // the scheduler's estimate; < 0 or NaN: not known
  int workers = 1;                    // ranks that run tasks
};

// The whole table, lines ending in '\n'.
std::string format_dry_run(const std::vector<PlannedTask>& tasks, const DryRunEstimate& e);

}  // namespace sphero
