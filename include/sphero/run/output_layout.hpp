#pragma once
// The shape of a task's output, known before the task runs: the names of its averages, its series
// columns, and the name and length of every measurement array. A sweep archive allocates each
// task's slot from it up front; it depends only on the options shared by the tasks of a sweep
// (the histogram bins), never on alpha, phi, gdot or seed (tested).
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "sphero/run/task_params.hpp"

namespace sphero {

struct OutputLayout {
  std::vector<std::string> averages;  // Summary keys, sorted (as summarize gives them)
  std::vector<std::string> series;    // Sampler::columns()
  std::vector<std::pair<std::string, std::size_t>> measurements;  // name, length; sorted

  bool operator==(const OutputLayout& o) const {
    return averages == o.averages && series == o.series && measurements == o.measurements;
  }
};

// From the very code that produces the output (summarize on a two-row series, the results of an
// empty contact measurement), so the layout cannot drift from what a run writes.
OutputLayout output_layout(const TaskParams& p);

}  // namespace sphero
