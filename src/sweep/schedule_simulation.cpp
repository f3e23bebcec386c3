#include "sphero/sweep/schedule_simulation.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <random>
#include <unordered_map>
#include <utility>

#include "sphero/core/error.hpp"

namespace sphero {

namespace {

// Own uniform and normal deviates from the (standard-specified) Mersenne twister, so a seed gives
// the same workload with any standard library; std::normal_distribution is implementation-defined.
struct Rng {
  std::mt19937_64 gen;
  explicit Rng(std::uint64_t seed) : gen(seed) {}
  double uniform() { return static_cast<double>(gen() >> 11) * 0x1.0p-53; }  // [0, 1)
  double normal() {  // Box-Muller, one of the pair
    const double u = 1.0 - uniform(), v = uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * v);
  }
  double lognormal(double sigma) { return std::exp(sigma * normal()); }  // median 1
};

struct AlphaCase {
  double alpha, phi_j;
  std::vector<double> extra_rates;  // below 1e-6
};

// phi_J rises from about 0.843 for disks to a maximum near alpha = 1 and falls again; rough values
// read off the paper's figure, used only to place each alpha's phi grid.
const std::vector<AlphaCase>& paper_cases() {
  static const std::vector<AlphaCase> cases = {
      {0, 0.842, {}},    {0.001, 0.843, {1e-7}}, {0.01, 0.847, {1e-7}}, {0.03, 0.852, {4e-7}},
      {0.06, 0.858, {}}, {0.12, 0.869, {}},      {0.25, 0.885, {}},     {0.5, 0.899, {}},
      {1, 0.906, {}},    {2, 0.897, {}},         {4, 0.871, {4e-7}}};
  return cases;
}

struct Worker {
  bool busy = false;
  std::size_t pos = 0;     // in the task list
  long long chunk = 0;     // steps of the chunk in progress (until its report)
  double chunk_start = 0;  // when it began
  double step_s = 0;       // true seconds per step of its task
};

}  // namespace

std::vector<SimTask> paper_workload(const WorkloadOptions& opt) {
  if (opt.phis < 1 || opt.seeds < 1)
    throw Error("schedule simulation: phis and seeds must be >= 1, got " +
                std::to_string(opt.phis) + " and " + std::to_string(opt.seeds));
  if (!(opt.mean_ns > 0) || opt.class_sigma < 0 || opt.task_sigma < 0 ||
      !(opt.phi_slope >= 0 && opt.phi_slope < 2) || !(opt.partial >= 0 && opt.partial <= 1))
    throw Error(
        "schedule simulation: wants mean_ns > 0, sigmas >= 0, 0 <= phi_slope < 2, "
        "0 <= partial <= 1");
  const double dt = 0.02;
  const std::vector<double> base_rates = {1e-4, 4e-5, 1e-5, 4e-6, 1e-6};
  Rng rng(opt.rng_seed);
  std::vector<SimTask> tasks;
  for (const AlphaCase& ac : paper_cases()) {
    const double class_ns = opt.mean_ns * rng.lognormal(opt.class_sigma);
    std::vector<double> rates = base_rates;
    rates.insert(rates.end(), ac.extra_rates.begin(), ac.extra_rates.end());
    for (double gdot : rates) {
      const double strain = gdot < 1e-6 ? 50 : 150;
      const long long N = ac.alpha == 4 && gdot == 4e-7 ? 2048 : 1024;
      const long long steps = std::llround(strain / (gdot * dt));
      for (int i = 0; i < opt.phis; ++i) {
        const double x = opt.phis == 1 ? 0.5 : double(i) / double(opt.phis - 1);  // grid position
        for (int seed = 1; seed <= opt.seeds; ++seed) {
          SimTask t;
          t.task.index = tasks.size();
          t.task.particles = N;
          t.task.speed_class = to_text(ac.alpha);
          t.alpha = ac.alpha;
          t.phi = ac.phi_j - 0.08 + 0.12 * x;
          t.gdot = gdot;
          t.seed = std::uint64_t(seed);
          t.true_ns = class_ns * (1 + opt.phi_slope * (x - 0.5)) * rng.lognormal(opt.task_sigma);
          // Always drawn, so `partial` changes nothing else.
          const double pick = rng.uniform(), done = rng.uniform();
          const long long done_steps =
              pick < opt.partial ? static_cast<long long>(done * static_cast<double>(steps)) : 0;
          t.task.steps = steps - done_steps;
          tasks.push_back(std::move(t));
        }
      }
    }
  }
  return tasks;
}

std::vector<SimTask> shuffled_indices(std::vector<SimTask> tasks, std::uint64_t rng_seed) {
  std::vector<std::size_t> perm(tasks.size());
  std::iota(perm.begin(), perm.end(), std::size_t(0));
  Rng rng(rng_seed);
  for (std::size_t i = perm.size(); i > 1; --i)  // Fisher-Yates, with our own deviates
    std::swap(perm[i - 1], perm[std::size_t(rng.uniform() * double(i))]);
  for (std::size_t i = 0; i < tasks.size(); ++i) tasks[i].task.index = perm[i];
  return tasks;
}

SimResult simulate(const std::vector<SimTask>& tasks, const SimOptions& opt) {
  if (opt.workers < 1 || !(opt.report_s > 0) || !(opt.guess_ns > 0) || !(opt.time_limit_s >= 0))
    throw Error(
        "schedule simulation: wants workers >= 1, report_s > 0, guess_ns > 0, time_limit_s >= 0");
  const std::size_t P = opt.workers;
  SimResult r;
  std::unordered_map<std::size_t, std::size_t> pos_of;
  std::vector<long long> left(tasks.size());
  double slowest_step = 0;
  for (std::size_t i = 0; i < tasks.size(); ++i) {
    const SimTask& t = tasks[i];
    if (!(t.true_ns > 0))
      throw Error("schedule simulation: task " + std::to_string(t.task.index) +
                  " has no true speed");
    pos_of[t.task.index] = i;
    left[i] = t.task.steps;
    r.total += t.true_seconds();
    r.longest = std::max(r.longest, t.true_seconds());
    slowest_step = std::max(slowest_step, static_cast<double>(t.task.particles) * t.true_ns * 1e-9);
  }
  if (opt.time_limit_s > 0 && opt.time_limit_s < slowest_step)
    throw Error("schedule simulation: a time limit of " + to_text(opt.time_limit_s) +
                " s is shorter than one step (" + to_text(slowest_step) + " s)");
  r.lower_bound = std::max(r.total / static_cast<double>(P), r.longest);
  // Each job rebuilds the scheduler; refuse what would not end in reasonable time.
  if (opt.time_limit_s > 0 && r.lower_bound / opt.time_limit_s > 2e4)
    throw Error("schedule simulation: a time limit of " + to_text(opt.time_limit_s) +
                " s makes over 20000 jobs of " + std::to_string(P) + " workers; give a longer one");

  // A restarted job knows only what is left; the speeds start again from the guess.
  const auto make_scheduler = [&] {
    std::vector<Scheduler::Task> todo;
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      if (left[i] == 0 && r.jobs > 1) continue;  // finished in an earlier job
      Scheduler::Task t = tasks[i].task;
      t.steps = left[i];
      todo.push_back(std::move(t));
    }
    return Scheduler(std::move(todo), opt.guess_ns, opt.order);
  };
  Scheduler sched = make_scheduler();

  std::vector<Worker> workers(P);
  using Event = std::pair<double, std::size_t>;  // (time, worker)
  std::priority_queue<Event, std::vector<Event>, std::greater<>> events;
  const auto start_chunk = [&](std::size_t k, double t) {
    Worker& w = workers[k];
    const long long per_report =
        std::max(1LL, static_cast<long long>(std::floor(opt.report_s / w.step_s)));
    w.chunk = std::min(left[w.pos], per_report);
    w.chunk_start = t;
    events.emplace(t + static_cast<double>(w.chunk) * w.step_s, k);
  };
  const auto give_work = [&](std::size_t k, double t) {
    Worker& w = workers[k];
    const std::optional<std::size_t> id = sched.next();
    w.busy = bool(id);
    if (!id) return;
    w.pos = pos_of.at(*id);
    const SimTask& task = tasks[w.pos];
    w.step_s = static_cast<double>(task.task.particles) * task.true_ns * 1e-9;
    start_chunk(k, t);
  };
  for (std::size_t k = 0; k < P; ++k) give_work(k, 0);

  double job_start = 0, quarter_time = -1;
  while (!events.empty()) {
    const auto [t, k] = events.top();
    if (opt.time_limit_s > 0 && t > job_start + opt.time_limit_s) {
      // The job's time limit: the driver stops handing out, every worker checkpoints and reports
      // its task interrupted (nothing lost), and the next job resumes what is left.
      const double end = job_start + opt.time_limit_s;
      sched.stop();
      for (Worker& w : workers) {
        if (!w.busy) continue;
        const long long done =
            std::min(w.chunk, static_cast<long long>(std::floor((end - w.chunk_start) / w.step_s)));
        left[w.pos] -= done;
        const std::size_t id = tasks[w.pos].task.index;
        sched.report(id, done, static_cast<double>(done) * w.step_s);
        sched.interrupt(id, left[w.pos]);
        ++r.reports;
        ++r.interruptions;
        w.busy = false;
      }
      if (!sched.complete())
        throw Error("schedule simulation: tasks still running after the job's end");
      events = {};
      job_start = end;
      ++r.jobs;
      sched = make_scheduler();
      for (std::size_t w = 0; w < P; ++w) give_work(w, end);
      continue;
    }
    events.pop();
    Worker& w = workers[k];
    const std::size_t id = tasks[w.pos].task.index;
    left[w.pos] -= w.chunk;
    sched.report(id, w.chunk, static_cast<double>(w.chunk) * w.step_s);
    ++r.reports;
    if (left[w.pos] == 0) {
      sched.finish(id);
      r.makespan = std::max(r.makespan, t);
      give_work(k, t);
    } else {
      start_chunk(k, t);
    }
    if (quarter_time < 0 && t >= r.lower_bound / 4) {
      quarter_time = t;
      r.estimate_at_quarter = sched.time_left(P);
    }
  }
  if (!sched.complete() || sched.counts().pending != 0)
    throw Error("schedule simulation: the scheduler ended with work left");
  r.ratio = r.lower_bound > 0 ? r.makespan / r.lower_bound : 1;
  if (quarter_time >= 0) r.actual_at_quarter = r.makespan - quarter_time;
  return r;
}

}  // namespace sphero
