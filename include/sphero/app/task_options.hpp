#pragma once
// The options that define one task (model, integration, schedule, start-up), read from the PETSc
// options database and validated before any work is done.
#include "sphero/run/task_params.hpp"

namespace sphero {

// Reads every task option (defaults from `p`), then validates; throws sphero::Error naming the
// option, its value and the allowed range.
TaskParams read_task_options(const TaskParams& defaults = TaskParams{});

}  // namespace sphero
