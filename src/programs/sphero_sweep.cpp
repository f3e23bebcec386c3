#include "sphero/app/signals.hpp"
#include "sphero/app/sweep_program.hpp"

int main(int argc, char** argv) {
  // Before MPI and PETSc start: a stop signal from SLURM in that time must not kill the job.
  sphero::install_stop_signal_handlers();
  return sphero::sweep_program(argc, argv);
}
