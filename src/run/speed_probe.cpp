#include "sphero/run/speed_probe.hpp"

#include <algorithm>
#include <chrono>

#include "sphero/core/error.hpp"
#include "sphero/run/task_run.hpp"

namespace sphero {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

SpeedProbe probe_speed(const SpeedProbeParams& sp) {
  if (sp.chunks < 1 || sp.chunk_steps < 1 || sp.warmup_steps < 0)
    throw Error("speed probe: needs at least one chunk of at least one step");
  const auto t0 = Clock::now();
  TaskParams p;
  p.N = sp.N;
  p.alpha = sp.alpha;
  p.phi = sp.phi;
  p.gdot = sp.gdot;
  p.seed = 1;
  const long long steps = sp.warmup_steps + sp.chunk_steps * sp.chunks;
  // Just long enough; sampling at the task's usual rate (every 0.01 strain) after the warm-up.
  p.strain = double(steps + 1) * p.gdot * p.dt;
  p.transient = double(sp.warmup_steps) * p.gdot * p.dt;
  p.sample_every = std::min(p.sample_every, p.strain - p.transient);
  TaskRun run(p);

  SpeedProbe r;
  r.N = p.N;
  r.relax_steps = run.relax_report().steps;
  run.advance(sp.warmup_steps);
  r.setup_seconds = seconds_since(t0);
  for (int k = 0; k < sp.chunks; ++k) {
    const auto c0 = Clock::now();
    const long long done = run.advance(sp.chunk_steps);
    const double s = seconds_since(c0);
    r.chunk_ns.push_back(s * 1e9 / (double(done) * double(p.N)));
    r.timed_steps += done;
  }
  std::vector<double> sorted = r.chunk_ns;
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  r.ns_per_particle_step = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  r.min_ns = sorted.front();
  r.max_ns = sorted.back();
  r.seconds = seconds_since(t0);
  return r;
}

}  // namespace sphero
