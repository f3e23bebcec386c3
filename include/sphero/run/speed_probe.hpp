#pragma once
// How fast this build steps on this machine: ns per particle-step (wall time of Heun steps,
// neighbour-list upkeep and the samples that fall in them, divided by N x steps), for cost
// estimates such as a sweep's dry run. A short representative task (N = 256, alpha = 1,
// phi = 0.85, gdot = 1e-4: placement and start-up relaxation through TaskRun, 1000 warm-up steps,
// then 9 timed chunks of 1000 steps) takes about 0.25 s. The median chunk is the estimate, the
// fastest and slowest chunk show the spread at that moment. Measured on this project's 2-core
// machine while it was busy with other builds: the slowest chunk of a probe up to 2.5 times the
// fastest, medians of repeated probes within about 30% of each other, and the probe agreed with
// sphero-bench at N = 1024 (same alpha, phi) to within that spread. Cost per particle-step also
// grows mildly with density and contact count, so it is an estimate, not a promise.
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
