#pragma once
// Thin glue between PETSc's options database and the project's exceptions. Every option is
// declared by the component that uses it, inside its own PetscOptionsBegin/End block with help
// text, so `-help` lists them all and `-options_file` works for every one.
#include <petscsys.h>

#include <initializer_list>
#include <string>

namespace sphero {

// Throws sphero::Error("<where>: PETSc error <code>: <message>") for a non-zero PETSc code.
void petsc_check(PetscErrorCode code, const char* where);

// Refuses, naming the option and the value, a numeric option whose value is not a number (or an
// integer option whose value is not an integer): PETSc's own message names neither.
void require_numbers(std::initializer_list<const char*> reals,
                     std::initializer_list<const char*> integers);

// Refuses options that no component read (a typo such as -phii must not pass silently).
void refuse_unused_options();

// True when -help was given (the program prints the option list and stops).
bool help_requested();

// RAII PetscInitialize / PetscFinalize. PETSc's own signal handler is disabled so SIGTERM and
// SIGUSR1 reach ours (checkpoint, then stop).
class PetscSession {
 public:
  PetscSession(int* argc, char*** argv, const char* help);
  ~PetscSession();
  PetscSession(const PetscSession&) = delete;
  PetscSession& operator=(const PetscSession&) = delete;
};

}  // namespace sphero
