#pragma once
// Options whose value is a list (-phi 0.80:0.90:0.01,0.905), read whole. PETSc's array getters
// (PetscOptionsGetRealArray, ...) stop at the caller's buffer and drop the rest without a word,
// and its string getters cut the text at theirs: a sweep list cut short would silently run a
// smaller sweep. So the value is taken from the options database itself, whatever its length
// (command line or -options_file), and parsed by the caller.
#include <petscsys.h>

#include <optional>
#include <string>

namespace sphero {

// Declares a list option inside the caller's PetscOptionsBegin/End block, so that -help shows it
// with its help and default text and the option counts as used; the value is then read with
// list_option_text (what -help shows as its current value may be shortened).
PetscErrorCode declare_list_option(PetscOptionItems* PetscOptionsObject, const char* name,
                                   const char* help, const std::string& default_text);

// The whole value of option `name` ("" when given without a value); nothing when not given.
std::optional<std::string> list_option_text(const char* name);

}  // namespace sphero
