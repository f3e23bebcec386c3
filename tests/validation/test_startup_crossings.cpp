// Validation (label "validation", not part of the default suite): how often does a run started the
// way production runs start end in crossed spines? Random placement + start-up relaxation + 10^4
// Heun steps at gdot = 1e-4, dt = 0.02, N = 1024, over 100 seeds, at the two hardest cases of the
// paper's sweep: alpha = 4 at phi = 0.905 (long rods at jamming) and alpha = 0.01 at phi = 0.86
// (nearly disks above jamming). The failure rate must be zero: a run that stops with a RunError
// loses a whole task of the sweep.
//
// Environment: SPHERO_CROSSING_SEEDS (default 100) runs seeds 1..n for a quick check;
// SPHERO_CROSSING_THREADS (default: all hardware threads) runs seeds in parallel (each seed is
// independent and deterministic, so the result does not depend on it).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "sphero/core/error.hpp"
#include "sphero/dynamics/heun_integrator.hpp"
#include "sphero/dynamics/initial_state.hpp"

namespace sphero {
namespace {

long env_or(const char* name, long fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  const long n = std::strtol(v, nullptr, 10);
  return n > 0 ? n : fallback;
}

struct Failure {
  std::uint64_t seed;
  long long step;  // -1: during placement or relaxation
  double strain;
  std::string what;
};

struct SeedResult {
  bool failed = false;
  Failure failure;
  long long relax_steps = 0;
  long long deep_contacts = 0;  // pairs with r < 0.05 d at the last step
  double min_r_over_d = 1;
};

SeedResult run_seed(double alpha, double phi, std::uint64_t seed, long long steps) {
  SeedResult r;
  try {
    PlacementParams pp;
    pp.N = 1024, pp.alpha = alpha, pp.phi = phi, pp.seed = seed;
    Configuration c = random_placement(pp);
    const RelaxReport rep = startup_relaxation(c, RelaxParams{});
    r.relax_steps = rep.steps;
    if (!rep.reached) {  // a start with spines still (nearly) touching is a failure too
      r.failed = true;
      r.failure = {seed, -1, 0.0,
                   "start-up relaxation did not reach its target: min r/d " +
                       std::to_string(rep.min_r_over_d) + " after " + std::to_string(rep.steps) +
                       " steps"};
      return r;
    }
    IntegratorParams ip;
    ip.gdot = 1e-4, ip.dt = 0.02;
    HeunIntegrator h(ip, c);
    try {
      for (long long s = 0; s < steps; ++s) h.step();
    } catch (const RunError& e) {
      r.failed = true;
      r.failure = {seed, e.step(), e.strain(), e.what()};
      return r;
    }
    ForceResult f;
    compute_forces(h.configuration(), h.neighbor_list(), KernelKind::Fast, Extras::Yes, f);
    r.deep_contacts = f.deep_contacts;
    r.min_r_over_d = f.contacts ? f.min_r_over_d : 1.0;
  } catch (const Error& e) {
    r.failed = true;
    r.failure = {seed, -1, 0.0, e.what()};
  }
  return r;
}

struct Case {
  double alpha, phi;
};

class StartupCrossings : public ::testing::TestWithParam<Case> {};

TEST_P(StartupCrossings, NoRunOf100SeedsEndsInCrossedSpines) {
  const Case k = GetParam();
  const long seeds = env_or("SPHERO_CROSSING_SEEDS", 100);
  const long threads = std::min<long>(
      seeds,
      env_or("SPHERO_CROSSING_THREADS", long(std::max(1u, std::thread::hardware_concurrency()))));
  const long long steps = 10000;
  std::vector<SeedResult> results(static_cast<std::size_t>(seeds));
  std::atomic<long> next{0};
  const auto t0 = std::chrono::steady_clock::now();
  auto worker = [&] {
    for (long i = next++; i < seeds; i = next++)
      results[std::size_t(i)] = run_seed(k.alpha, k.phi, std::uint64_t(i + 1), steps);
  };
  std::vector<std::thread> pool;
  for (long t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  long failures = 0;
  long long relax_max = 0, deep = 0;
  double min_rd = 1;
  for (const SeedResult& r : results) {
    relax_max = std::max(relax_max, r.relax_steps);
    deep += r.deep_contacts;
    min_rd = std::min(min_rd, r.min_r_over_d);
    if (!r.failed) continue;
    ++failures;
    std::cout << "  seed " << r.failure.seed << ": "
              << (r.failure.step < 0 ? std::string("before shearing")
                                     : "step " + std::to_string(r.failure.step))
              << ": " << r.failure.what << "\n";
  }
  std::cout << "alpha " << k.alpha << " phi " << k.phi << ": " << failures << " failures in "
            << seeds << " seeds (N 1024, " << steps << " steps at gdot 1e-4), " << secs << " s on "
            << threads << " threads; longest relaxation " << relax_max
            << " steps; at the end: smallest r/d " << min_rd << ", " << deep
            << " contacts with r < 0.05 d in all\n";
  RecordProperty("failures", std::to_string(failures));
  RecordProperty("seeds", std::to_string(seeds));
  RecordProperty("seconds", std::to_string(secs));
  EXPECT_EQ(failures, 0);
}

INSTANTIATE_TEST_SUITE_P(HardestCases, StartupCrossings,
                         ::testing::Values(Case{4.0, 0.905}, Case{0.01, 0.86}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return i.param.alpha > 1 ? std::string("alpha4_phi0905")
                                                    : std::string("alpha001_phi086");
                         });

}  // namespace
}  // namespace sphero
