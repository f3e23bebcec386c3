#pragma once
// The result of one task as a self-describing HDF5 file:
//   /                  attributes: format, format_version, code_version, version, compiler,
//                      build_type, build_flags, isa, units
//   /parameters        one attribute per task option (alpha, phi, gdot, seed, N, ...)
//   /run               attributes: steps, strain, samples, list_builds, relax_steps,
//                      relax_min_r_over_d, relax_reached, wall_seconds, series_every, status,
//                      earlier_builds (only when other builds ran parts of the task)
//   /series/<column>   sampled time series (every series_every-th sample; statistics use all)
//   /averages          table: name (strings), value, error, converged (0/1), samples, block_size,
//                      tau_int, tau_int_error, n_eff, strain_needed (format_version 2; a
//                      version-1 file, without them, reads back with NaN there)
//   /measurements/<k>  accumulated arrays of the measurements (histograms, bin edges, ...)
// Built in memory and written like every file of ours (AtomicFile: <path>.tmp, fsync, rename,
// directory fsync): a crash leaves either the old file or the new one, never a torn one. A failed
// write throws IoError and leaves the old file and no temporary file.
#include <string>
#include <vector>

#include "sphero/core/array_map.hpp"
#include "sphero/core/provenance.hpp"
#include "sphero/dynamics/initial_state.hpp"
#include "sphero/measure/sampler.hpp"
#include "sphero/run/summary.hpp"
#include "sphero/run/task_output.hpp"
#include "sphero/run/task_params.hpp"

namespace sphero {

void write_task_result(const std::string& path, const TaskParams& params, const Provenance& prov,
                       const RunInfo& info, const SampleSeries& series, const Summary& summary,
                       const ArrayMap& measurements);

// A result file read back whole, with its final configuration (a text file, exact): what the
// task produced, its options and the build that wrote it. Throws Error naming the file and what
// is wrong (not a task result, a missing part).
struct TaskResult {
  TaskParams params;
  Provenance build;
  TaskOutput output;
};
TaskResult read_task_result(const std::string& path, const std::string& final_config);

// Reading back (tests, tools): all datasets of a group as arrays of doubles, and the numeric
// attributes of a group.
ArrayMap read_result_group(const std::string& path, const std::string& group);
ArrayMap read_result_attributes(const std::string& path, const std::string& group);
// A dataset of strings (e.g. "averages/name").
std::vector<std::string> read_result_strings(const std::string& path, const std::string& dataset);
std::string read_result_string_attribute(const std::string& path, const std::string& group,
                                         const std::string& name);

}  // namespace sphero
