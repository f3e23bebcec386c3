#include "sphero/app/archive_program.hpp"

int main(int argc, char** argv) {
  return sphero::archive_program(argc, argv);
}
