#pragma once
// The task the end-to-end and session tests run: 64 particles, 5000 steps, the transient 1000
// steps, a sample every 100 steps (40 samples), blocks of 8 samples for the histograms. Most of a
// run's wall time is the start-up of MPI and PETSc.
#include "sphero/run/task_params.hpp"

namespace sphero::test {

inline TaskParams small_task() {
  TaskParams p;
  p.N = 64;
  p.alpha = 1;
  p.phi = 0.8;
  p.gdot = 1e-2;
  p.strain = 1;
  p.transient = 0.2;
  p.sample_every = 0.02;
  p.block_samples = 8;
  return p;
}

}  // namespace sphero::test
