#pragma once
// The definition of a sweep, read from PETSc's options database (command line or
// -options_file): the lists -alpha, -phi, -gdot and -seed whose Cartesian product is the set of
// tasks (syntax in sweep/sweep_plan.hpp: numbers and ranges start:stop:step as exact decimals),
// -strain_for_gdot, and the model and schedule options every task shares, which are sphero-run's
// own (same names, defaults and help; app/task_options.hpp). Every option shows in -help.
#include "sphero/sweep/sweep_plan.hpp"

namespace sphero {

// Reads every sweep option (defaults from `defaults`), lists read whole however long, and runs
// SweepSpec::check(); throws sphero::Error naming the option, the offending item or value and
// what is allowed. The ranges of each task's values are checked by plan_tasks.
SweepSpec read_sweep_options(const SweepSpec& defaults = SweepSpec{});

}  // namespace sphero
