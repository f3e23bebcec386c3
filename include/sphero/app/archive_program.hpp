#pragma once
// sphero-archive: look at, rebuild, merge and export sweep archives (one process; the usage text
// in archive_program.cpp lists the commands).
namespace sphero {

int archive_program(int argc, char** argv);

}  // namespace sphero
