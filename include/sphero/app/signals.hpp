#pragma once
// SIGTERM, SIGUSR1 (what SLURM sends before a time limit) and SIGINT only set a flag; the task
// session checks it between chunks of steps, writes a checkpoint and stops cleanly.
namespace sphero {

// Called first thing in main(), before MPI and PETSc start (which take a while): a stop signal
// from then on is caught. A stop signal that was blocked and pending when the program started is
// delivered here. SIGXFSZ is ignored, so a file-size limit (ulimit -f) makes a write fail with
// EFBIG, which is reported, instead of killing the program.
void install_stop_signal_handlers();
bool stop_requested();
int stop_signal();  // the signal that asked us to stop, 0 if none

}  // namespace sphero
