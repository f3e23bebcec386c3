#include "sphero/app/list_option.hpp"

#include <algorithm>
#include <cstring>

#include "sphero/app/petsc_options.hpp"

namespace sphero {

PetscErrorCode declare_list_option(PetscOptionItems* PetscOptionsObject, const char* name,
                                   const char* help, const std::string& default_text) {
  // For -help and the used-option bookkeeping only: this buffer may hold a shortened value.
  char shown[256];
  const std::size_t n = std::min(default_text.size(), sizeof shown - 1);
  std::memcpy(shown, default_text.data(), n);
  shown[n] = '\0';
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsString(name, help, "", shown, shown, sizeof shown, nullptr));
  PetscFunctionReturn(0);
}

std::optional<std::string> list_option_text(const char* name) {
  const char* value = nullptr;
  PetscBool set = PETSC_FALSE;
  // The database's own copy of the value: never cut.
  petsc_check(PetscOptionsFindPair(nullptr, nullptr, name, &value, &set), "options");
  if (!set) return std::nullopt;
  return std::string(value ? value : "");
}

}  // namespace sphero
