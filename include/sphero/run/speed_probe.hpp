#pragma once
// How fast this build steps on this machine: ns per particle-step (wall time of Heun steps,
// neighbour-list upkeep and the samples that fall in them, divided by N x steps), for cost
// estimates such as a sweep's dry run. A short representative task (N = 256, alpha = 1,
// phi = 0.85, gdot = 1e-4: placement and start-up relaxation through TaskRun, a warm-up, then
// timed chunks of steps) takes well under 2 s. The median of the chunks is the estimate; the
// fastest and slowest chunk give its spread on this machine at this moment (on a quiet core a few
// per cent; other work on the machine widens it). Per-step cost grows mildly with density and
// with the contact count, and N = 256 fits the caches better than the paper's N = 1024 (measured:
// within about 10% of sphero-bench at N = 1024), so it is an estimate, not a promise.
#include <vector>

namespace sphero {

struct SpeedProbeParams {
  long long N = 256;
  double alpha = 1;
  double phi = 0.85;
  double gdot = 1e-4;
  long long warmup_steps = 1000;
  long long chunk_steps = 1000;
  int chunks = 9;
};

struct SpeedProbe {
  double ns_per_particle_step = 0;  // median over the chunks
  double min_ns = 0;                // fastest chunk
  double max_ns = 0;                // slowest chunk
  std::vector<double> chunk_ns;     // every chunk, in the order run
  long long N = 0;
  long long timed_steps = 0;
  long long relax_steps = 0;
  double setup_seconds = 0;  // placement and relaxation
  double seconds = 0;        // the whole probe
};

// Runs the probe (single-threaded, deterministic trajectory; only the timings vary).
SpeedProbe probe_speed(const SpeedProbeParams& p = SpeedProbeParams{});

}  // namespace sphero
