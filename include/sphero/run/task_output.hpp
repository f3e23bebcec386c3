#pragma once
// What a finished task produced: the content of its result file and of its slot in a sweep
// archive. Plain data, so the formats (io/) and the programs (app/) share it.
#include <string>

#include "sphero/core/array_map.hpp"
#include "sphero/dynamics/initial_state.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/measure/sampler.hpp"
#include "sphero/run/summary.hpp"

namespace sphero {

struct RunInfo {
  long long steps = 0;
  double strain = 0;
  long long list_builds = 0;
  RelaxReport relax;
  double wall_seconds = 0;  // of the session that finished the task
  long long series_every = 1;
  std::string status = "finished";
  std::string earlier_builds;  // other builds that ran parts of the task (-accept_other_build)
};

struct TaskOutput {
  RunInfo info;
  SampleSeries series;    // every sample
  Summary summary;        // averages with errors
  ArrayMap measurements;  // histogram-type results (Sampler::results)
  Configuration final_config;
};

}  // namespace sphero
