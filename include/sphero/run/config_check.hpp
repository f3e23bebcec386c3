#pragma once
// A start configuration given by the user (-input_config) must be the model of the task options:
// otherwise the run would silently be another task than its parameters (and its result file) say.
#include <string>

#include "sphero/geometry/configuration.hpp"
#include "sphero/run/task_params.hpp"

namespace sphero {

// Refuses (sphero::Error "configuration '<source>': ..." naming the option) a configuration that
// is not the model of `p`: N different from -N; a radius that is neither 0.5 nor
// 0.5 * -size_ratio, or not N/2 of each; A/R different from -alpha; a packing fraction that
// differs from -phi. Shapes and phi are compared to 1e-9 relative (A must be exactly 0 for
// -alpha 0). `source` names where the configuration came from (its file).
void check_configuration_matches(const Configuration& c, const TaskParams& p,
                                 const std::string& source);

}  // namespace sphero
