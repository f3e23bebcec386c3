#pragma once
// sphero-sweep: a whole sweep of (alpha, phi, gdot, seed) tasks on MPI, into one archive. Rank 0
// schedules (longest expected task first, sweep/scheduler.hpp) and writes the task table; every
// other rank runs tasks through the task session and writes its task's rows. Started without
// mpirun it runs as one rank, the tasks one after another.
//
// Exit codes (the same on every rank):
//   0  every task of the sweep finished
//   1  bad options or files (nothing run)
//   3  the sweep ran to its end but some tasks failed (their messages are in the archive)
//   74 a write failed (full disk, quota): the sweep stopped; free space and run it again
//   75 stopped by SIGTERM/SIGUSR1/SIGINT on any rank or by -max_hours, after every running task
//      wrote its checkpoint: run the same command again to continue
//   70 an error that could not be contained: the job was aborted (MPI_Abort)
#include "sphero/sweep/sweep_plan.hpp"

namespace sphero {

inline constexpr int kSweepOk = 0, kSweepBadInput = 1, kSweepSomeFailed = 3, kSweepIoError = 74,
                     kSweepInterrupted = 75, kSweepAborted = 70;

int sweep_program(int argc, char** argv);

// The built-in sweep of a run without any option: 8 small tasks (N = 256, alpha 0 and 1, phi 0.8
// and 0.85, gdot 1e-3 and 4e-4, strain 20), a few minutes on two cores.
SweepSpec default_sweep();

}  // namespace sphero
