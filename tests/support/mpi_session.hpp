#pragma once
// MPI for tests that call MPI-IO in process (the sweep archive): initialised before main() and
// finalised at exit, as a singleton (no launcher). Each process gets its own session folder:
// singletons started side by side by ctest -j race for one otherwise.
#include <mpi.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>

// Open MPI keeps allocations of its own to the exit, which LeakSanitizer reports from frames it
// cannot name (as for the app tests, tests/CMakeLists.txt): in a test program that starts MPI,
// leak reports are off (also while ctest lists its tests). Used only by sanitizer builds.
extern "C" __attribute__((used)) const char* __asan_default_options() {
  return "detect_leaks=0";
}

namespace sphero::test {

struct MpiSession {
  MpiSession() {
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    ::setenv("OMPI_MCA_ess_singleton_isolated", "1", 1);
    const std::string dir = "/tmp/sphero_test_ompi_" + std::to_string(::getpid());
    ::mkdir(dir.c_str(), 0700);
    ::setenv("OMPI_MCA_orte_tmpdir_base", dir.c_str(), 1);
    int ready = 0;
    MPI_Initialized(&ready);
    if (!ready) MPI_Init(nullptr, nullptr);
  }
  ~MpiSession() {
    int done = 0;
    MPI_Finalized(&done);
    if (!done) MPI_Finalize();
  }
};

inline MpiSession mpi_session;  // one per test program

}  // namespace sphero::test
