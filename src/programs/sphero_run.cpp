#include "sphero/app/run_program.hpp"

int main(int argc, char** argv) {
  return sphero::run_program(argc, argv);
}
