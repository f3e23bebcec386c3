#include "sphero/app/run_program.hpp"
#include "sphero/app/signals.hpp"

int main(int argc, char** argv) {
  // First of all: MPI and PETSc take a while to start, and a stop signal in that time must not
  // kill the task without its exit code.
  sphero::install_stop_signal_handlers();
  return sphero::run_program(argc, argv);
}
