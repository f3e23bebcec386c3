#pragma once
// The options that define one task (model, integration, schedule, start-up), read from the PETSc
// options database and validated before any work is done. The model and schedule options
// (everything but alpha, phi, gdot and seed) are declared here once and used by both sphero-run
// (one task) and sphero-sweep (every task of a sweep): same names, defaults and help texts.
#include <petscsys.h>

#include <vector>

#include "sphero/run/task_params.hpp"

namespace sphero {

// One model or schedule option. Its name without the dash is its key in TaskParams::to_map().
struct ModelOption {
  const char* name;  // "-N"
  const char* help;
  bool integer;
};

// Every model option, in the order they are declared (and listed by -help).
const std::vector<ModelOption>& model_options();

// Declares every model option inside the caller's PetscOptionsBegin/End block (the parameter
// must carry this name for PETSc's macros), reading the values into `p`, whose values are the
// defaults shown by -help.
PetscErrorCode declare_model_options(PetscOptionItems* PetscOptionsObject, TaskParams* p);

// Refuses, naming it and its value, a model option that is not a number (or not an integer).
void require_model_numbers();

// Reads every task option (defaults from `p`), then validates; throws sphero::Error naming the
// option, its value and the allowed range.
TaskParams read_task_options(const TaskParams& defaults = TaskParams{});

}  // namespace sphero
