#include "sphero/app/petsc_options.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "sphero/core/error.hpp"

namespace sphero {

void petsc_check(PetscErrorCode code, const char* where) {
  if (code == 0) return;
  const char* text = nullptr;
  PetscErrorMessage(code, &text, nullptr);
  std::ostringstream m;
  m << where << ": PETSc error " << int(code) << (text ? std::string(": ") + text : "");
  throw Error(m.str());
}

void refuse_unused_options() {
  PetscInt n = 0;
  char** names = nullptr;
  char** values = nullptr;
  petsc_check(PetscOptionsLeftGet(nullptr, &n, &names, &values), "options");
  std::ostringstream m;
  int unknown = 0;
  for (PetscInt k = 0; k < n; ++k) {
    const std::string name = names[k];
    // PETSc's own run-time options are not ours to refuse.
    static const char* const kPetsc[] = {"no_signal_handler",
                                         "options_left",
                                         "options_view",
                                         "options_monitor",
                                         "options_monitor_cancel",
                                         "help",
                                         "version",
                                         "info",
                                         "memory_view",
                                         "fp_trap",
                                         "petsc_sleep",
                                         "tmp",
                                         "shared_tmp",
                                         "not_shared_tmp",
                                         "get_total_flops"};
    bool petsc = false;
    for (const char* p : kPetsc) petsc = petsc || name == p;
    if (petsc || name.rfind("malloc", 0) == 0 || name.rfind("log_", 0) == 0 ||
        name.rfind("on_error_", 0) == 0 || name.rfind("device_", 0) == 0)
      continue;
    m << (unknown++ ? ", " : "") << "-" << name << (values[k] ? std::string(" ") + values[k] : "");
  }
  petsc_check(PetscOptionsLeftRestore(nullptr, &n, &names, &values), "options");
  if (unknown)
    throw Error("options: unknown option" + std::string(unknown > 1 ? "s " : " ") + m.str() +
                " (see -help for the list)");
}

void require_numbers(std::initializer_list<const char*> reals,
                     std::initializer_list<const char*> integers) {
  auto check = [](const char* name, bool integer) {
    char buf[PETSC_MAX_PATH_LEN];
    PetscBool set = PETSC_FALSE;
    petsc_check(PetscOptionsGetString(nullptr, nullptr, name, buf, sizeof buf, &set), "options");
    if (!set) return;
    const std::string v = buf;
    char* end = nullptr;
    errno = 0;
    bool ok;
    if (integer) {
      const long long x = std::strtoll(v.c_str(), &end, 10);
      ok = !v.empty() && *end == '\0' && errno != ERANGE && x > -2147483648LL && x < 2147483647LL;
    } else {
      const double x = std::strtod(v.c_str(), &end);
      ok = !v.empty() && *end == '\0';
      // ERANGE also flags underflow (1e-320 is a valid, subnormal double: the option's range
      // check speaks for it); only overflow is not a value.
      if (ok && errno == ERANGE && std::abs(x) > 1)
        throw Error(std::string("option ") + name + " '" + v + "' is too large for a double");
    }
    if (!ok)
      throw Error(std::string("option ") + name + " '" + v + "' is not " +
                  (integer ? "an integer (decimal digits)" : "a number"));
  };
  for (const char* n : reals) check(n, false);
  for (const char* n : integers) check(n, true);
}

bool help_requested() {
  PetscBool h = PETSC_FALSE;
  petsc_check(PetscOptionsHasHelp(nullptr, &h), "options");
  return h == PETSC_TRUE;
}

PetscSession::PetscSession(int* argc, char*** argv, const char* help) {
  petsc_check(PetscOptionsSetValue(nullptr, "-no_signal_handler", nullptr), "PETSc start-up");
  petsc_check(PetscInitialize(argc, argv, nullptr, help), "PETSc start-up");
  // Errors come back as codes and become our exceptions; no PETSc traceback on the terminal.
  PetscPushErrorHandler(PetscReturnErrorHandler, nullptr);
}

PetscSession::~PetscSession() {
  PetscFinalize();
}

}  // namespace sphero
