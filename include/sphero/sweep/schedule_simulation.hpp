#pragma once
// A discrete-event simulation of the sweep driver around the Scheduler: P workers, true task
// durations that the scheduler does not know (a per-class speed it has to learn from the reports,
// times a per-task factor it never learns), progress reports at fixed intervals, and optionally
// job time limits after which every task is interrupted and a fresh scheduler resumes the rest.
// The measure is makespan / max(total true time / P, longest true time), which no schedule can
// beat. Used by sphero-schedsim and by the scheduler's tests.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphero/sweep/scheduler.hpp"

namespace sphero {

struct SimTask {
  Scheduler::Task task;  // what the scheduler is told (steps: what is left)
  double alpha = 0, phi = 0, gdot = 0;
  std::uint64_t seed = 0;
  double true_ns = 0;  // ns per particle-step this task really takes
  double true_seconds() const {
    return static_cast<double>(task.particles) * static_cast<double>(task.steps) * true_ns * 1e-9;
  }
};

// The paper's sweep (SPEC section 5) as a synthetic workload, tasks in nested-loop order alpha,
// gdot (fast to slow), phi, seed, indexed 0, 1, ...: every alpha at gdot 1e-4, 4e-5, 1e-5, 4e-6,
// 1e-6, plus 4e-7 for alpha 0.03 and 4 and 1e-7 for alpha 0.01 and 0.001; strain 150, and 50 below
// 1e-6; N 1024, 2048 for alpha 4 at 4e-7; `phis` packing fractions from phi_J(alpha) - 0.08 to
// phi_J(alpha) + 0.04 (an approximate phi_J; labels only) and `seeds` seeds. Defaults: 59 (alpha,
// gdot) pairs x 17 x 2 = 2006 tasks.
struct WorkloadOptions {
  int phis = 17;
  int seeds = 2;
  std::uint64_t rng_seed = 1;
  double mean_ns = 45;       // true speed of a typical class
  double class_sigma = 0.3;  // lognormal spread of the true per-class speeds
  double phi_slope = 0.3;    // denser is slower: factor 1 - slope/2 .. 1 + slope/2 over the grid
  double task_sigma = 0.2;   // lognormal per-task factor on top
  double partial = 0;        // this fraction of the tasks has a uniform part of its steps done
};
std::vector<SimTask> paper_workload(const WorkloadOptions& opt);

struct SimOptions {
  std::size_t workers = 1;
  double guess_ns = 30;   // the scheduler's initial speed guess
  double report_s = 600;  // a worker reports every this many seconds of its task
  Scheduler::Order order = Scheduler::Order::longest_first;
  double time_limit_s = 0;  // > 0: jobs of this length; each restart forgets the speeds
};

struct SimResult {
  double makespan = 0;     // seconds from the start to the last task's end
  double total = 0;        // true seconds of all the work
  double longest = 0;      // true seconds of the longest task
  double lower_bound = 0;  // max(total / workers, longest)
  double ratio = 0;        // makespan / lower_bound
  std::size_t reports = 0, jobs = 1, interruptions = 0;
  // The scheduler's time_left() at the first event past a quarter of the lower bound, and the
  // time that really was left then.
  double estimate_at_quarter = 0, actual_at_quarter = 0;
};

// Runs the workload; the tasks' indices are the scheduler's indices (first-come follows them).
SimResult simulate(const std::vector<SimTask>& tasks, const SimOptions& opt);

// The same tasks with their indices a random permutation (seeded): first-come then is a random
// order.
std::vector<SimTask> shuffled_indices(std::vector<SimTask> tasks, std::uint64_t rng_seed);

}  // namespace sphero
