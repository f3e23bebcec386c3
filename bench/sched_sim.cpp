// The sweep scheduler in a discrete-event simulation of the paper's sweep: makespan over the
// lower bound max(total / P, longest) for P workers, for the scheduler's longest-expected-first
// order and, for comparison, the same scheduler handing out in a random order and in the task
// table's order. Prints a Markdown table. See include/sphero/sweep/schedule_simulation.hpp.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "sphero/core/error.hpp"
#include "sphero/sweep/schedule_simulation.hpp"

using namespace sphero;

namespace {

const char* kHelp =
    "usage: sphero-schedsim [options]\n"
    "Simulates the sweep driver's scheduling on a synthetic workload with the paper's sweep\n"
    "(SPEC section 5) and prints makespan / max(total / P, longest) as a Markdown table.\n"
    "\n"
    "Workers and driver:\n"
    "  --workers LIST     worker counts, comma-separated (default 1,2,4,...,1024)\n"
    "  --guess NS         the scheduler's initial speed guess, ns per particle-step (30)\n"
    "  --report S         seconds between a worker's progress reports (600)\n"
    "  --time-limit S     jobs of S seconds: at the limit every task is interrupted and a\n"
    "                     fresh scheduler resumes the rest, speeds forgotten (0: none)\n"
    "  --shuffle-seed K   seed of the random order (7)\n"
    "Workload:\n"
    "  --phis N           packing fractions per alpha (17)\n"
    "  --seeds N          seeds per (alpha, phi, gdot) (2)\n"
    "  --seed K           seed of the synthetic speeds (1)\n"
    "  --mean-ns NS       true median speed of a class (45)\n"
    "  --class-sigma S    lognormal spread of the true per-alpha speeds (0.3)\n"
    "  --task-sigma S     lognormal per-task factor on top (0.2)\n"
    "  --phi-slope S      denser is slower by this factor across the phi grid (0.3)\n"
    "  --partial F        fraction of tasks already part done, as on a restart (0)\n"
    "  --help             this text\n";

double number(const char* opt, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(v))
    throw Error(std::string("sphero-schedsim: ") + opt + " wants a number, got '" + text + "'");
  return v;
}

std::vector<std::size_t> counts(const char* text) {
  std::vector<std::size_t> out;
  std::string s = text;
  std::size_t at = 0;
  while (at <= s.size()) {
    const std::size_t comma = std::min(s.find(',', at), s.size());
    const double v = number("--workers", s.substr(at, comma - at).c_str());
    if (v < 1 || v != std::floor(v))
      throw Error("sphero-schedsim: --workers wants whole numbers >= 1, got '" + s + "'");
    out.push_back(static_cast<std::size_t>(v));
    at = comma + 1;
  }
  return out;
}

std::string days(double seconds) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", seconds / 86400);
  return buf;
}

}  // namespace

int main(int argc, char** argv) try {
  std::vector<std::size_t> workers;
  for (std::size_t p = 1; p <= 1024; p *= 2) workers.push_back(p);
  WorkloadOptions wl;
  SimOptions sim;
  std::uint64_t shuffle_seed = 7;
  for (int a = 1; a < argc; ++a) {
    const std::string k = argv[a];
    if (k == "--help" || k == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (a + 1 >= argc) throw Error("sphero-schedsim: unknown option or missing value: " + k);
    const char* v = argv[++a];
    if (k == "--workers")
      workers = counts(v);
    else if (k == "--guess")
      sim.guess_ns = number("--guess", v);
    else if (k == "--report")
      sim.report_s = number("--report", v);
    else if (k == "--time-limit")
      sim.time_limit_s = number("--time-limit", v);
    else if (k == "--shuffle-seed")
      shuffle_seed = static_cast<std::uint64_t>(number("--shuffle-seed", v));
    else if (k == "--phis")
      wl.phis = static_cast<int>(number("--phis", v));
    else if (k == "--seeds")
      wl.seeds = static_cast<int>(number("--seeds", v));
    else if (k == "--seed")
      wl.rng_seed = static_cast<std::uint64_t>(number("--seed", v));
    else if (k == "--mean-ns")
      wl.mean_ns = number("--mean-ns", v);
    else if (k == "--class-sigma")
      wl.class_sigma = number("--class-sigma", v);
    else if (k == "--task-sigma")
      wl.task_sigma = number("--task-sigma", v);
    else if (k == "--phi-slope")
      wl.phi_slope = number("--phi-slope", v);
    else if (k == "--partial")
      wl.partial = number("--partial", v);
    else
      throw Error("sphero-schedsim: unknown option " + k + " (see --help)");
  }

  const std::vector<SimTask> tasks = paper_workload(wl);
  const std::vector<SimTask> shuffled = shuffled_indices(tasks, shuffle_seed);
  double total = 0, longest = 0;
  for (const SimTask& t : tasks) {
    total += t.true_seconds();
    longest = std::max(longest, t.true_seconds());
  }
  std::printf(
      "%zu tasks, %s core-days in all, longest %s days; guess %s ns, reports every %s s%s\n\n",
      tasks.size(), days(total).c_str(), days(longest).c_str(), to_text(sim.guess_ns).c_str(),
      to_text(sim.report_s).c_str(),
      sim.time_limit_s > 0 ? (", jobs of " + to_text(sim.time_limit_s) + " s").c_str() : "");
  const bool jobs = sim.time_limit_s > 0;
  std::printf(
      "| P | lower bound (days) | longest-first | random order | table order | "
      "time left at 1/4: estimate / actual |%s\n",
      jobs ? " jobs, interruptions (longest-first) |" : "");
  std::printf("|---:|---:|---:|---:|---:|---:|%s\n", jobs ? "---:|" : "");
  double worst = 0;
  for (std::size_t p : workers) {
    SimOptions o = sim;
    o.workers = p;
    o.order = Scheduler::Order::longest_first;
    const SimResult lpt = simulate(tasks, o);
    o.order = Scheduler::Order::by_index;
    const SimResult rnd = simulate(shuffled, o);
    const SimResult fcfs = simulate(tasks, o);
    if (p <= 256) worst = std::max(worst, lpt.ratio);
    std::printf("| %zu | %s | %.3f | %.3f | %.3f | %.2f |", p, days(lpt.lower_bound).c_str(),
                lpt.ratio, rnd.ratio, fcfs.ratio,
                lpt.actual_at_quarter > 0 ? lpt.estimate_at_quarter / lpt.actual_at_quarter : 0);
    if (jobs) std::printf(" %zu, %zu |", lpt.jobs, lpt.interruptions);
    std::printf("\n");
  }
  std::printf("\nlongest-first, worst ratio for P <= 256: %.3f (goal <= 1.05)\n", worst);
  return 0;
} catch (const std::exception& e) {
  std::fprintf(stderr, "%s\n", e.what());
  return 2;
}
