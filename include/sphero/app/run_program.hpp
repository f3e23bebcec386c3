#pragma once
// sphero-run: one task from the PETSc options database. Exit codes:
//   0  finished (result written)            1  bad options or files (nothing run)
//   3  the run stopped on an error (crossed spines, non-finite value); the last checkpoint stays
//   75 stopped by SIGTERM/SIGUSR1/SIGINT after writing a checkpoint: run again to continue
namespace sphero {

inline constexpr int kExitOk = 0, kExitBadInput = 1, kExitRunError = 3, kExitInterrupted = 75;

int run_program(int argc, char** argv);

}  // namespace sphero
