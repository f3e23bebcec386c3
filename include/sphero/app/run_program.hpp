#pragma once
// sphero-run: one task from the PETSc options database. Exit codes:
//   0  finished (result written)            1  bad options or files (nothing run)
//   3  the task failed (crossed spines, a non-finite value, a placement or relaxation that cannot
//      succeed); the last checkpoint stays
//   74 a write failed after work was done (full disk, quota, file-size limit); the last good
//      checkpoint stays: free space and run again to continue (EX_IOERR of sysexits.h)
//   75 stopped by SIGTERM/SIGUSR1/SIGINT (after writing a checkpoint when there was work to
//      save) or by -stop_after_steps: run again to continue (EX_TEMPFAIL)
namespace sphero {

inline constexpr int kExitOk = 0, kExitBadInput = 1, kExitRunError = 3, kExitIoError = 74,
                     kExitInterrupted = 75;

int run_program(int argc, char** argv);

}  // namespace sphero
