#pragma once
// SIGTERM, SIGUSR1 (what SLURM sends before a time limit) and SIGINT only set a flag; the run
// loop checks it between chunks of steps, writes a checkpoint and stops cleanly.
namespace sphero {

void install_stop_signal_handlers();
bool stop_requested();
int stop_signal();  // the signal that asked us to stop, 0 if none

}  // namespace sphero
