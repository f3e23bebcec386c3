#pragma once
// Before a sweep runs (rank 0 alone): its archive is created, or checked against the sweep's
// options and build, grown by the planned tasks it lacks, and brought up to date with the per-task
// files (the ground truth): a task whose result file is complete but whose slot is not (the job
// was killed in between) is filled from the file. What is left to run comes out, each task with
// the steps it had done when last recorded (for the cost estimate only).
#include <cstddef>
#include <string>
#include <vector>

#include "sphero/io/archive.hpp"
#include "sphero/sweep/sweep_plan.hpp"

namespace sphero {

struct SweepFiles {
  std::string archive;   // the sweep's HDF5 archive
  std::string task_dir;  // per-task results, final configurations and checkpoints
};

struct SweepSetupOptions {
  long long series_points = 500;    // per-task series rows kept in the archive
  bool retry_failed = false;        // run failed tasks again
  bool accept_other_build = false;  // continue an archive that another build created
};

struct SweepSetup {
  std::vector<std::size_t> slot;      // the archive slot of each planned task
  std::vector<std::size_t> to_run;    // planned tasks still to run, by plan index
  std::vector<long long> steps_done;  // of each planned task, as last recorded in the archive
  std::size_t finished = 0;           // planned tasks already finished
  std::size_t failed = 0;             // planned tasks failed before (not retried)
  std::size_t filled = 0;             // slots filled from result files now
  std::size_t added = 0;              // planned tasks the archive did not have
  std::size_t others = 0;             // tasks in the archive that this sweep does not plan
  bool created = false;
};

// Throws Error for a refusal (an archive of another model, build or strain; a damaged archive:
// the message says how to rebuild it) and IoError when a write fails.
SweepSetup prepare_sweep(const std::vector<PlannedTask>& plan, const TaskParams& model,
                         const SweepFiles& files, const SweepSetupOptions& options);

// The archive spec of a sweep of this model, built by this build.
ArchiveSpec sweep_archive_spec(const TaskParams& model, long long series_points);

}  // namespace sphero
