#include "sphero/app/sweep_setup.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>

#include "sphero/core/error.hpp"
#include "sphero/core/wall_clock.hpp"
#include "sphero/io/atomic_file.hpp"
#include "sphero/io/result_file.hpp"

namespace sphero {
namespace {

namespace fs = std::filesystem;

void make_folder(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw IoError("task folder '" + dir + "': cannot create it: " + ec.message());
}

bool has_checkpoint(const std::string& result) {
  const std::string chk = result + ".chk";
  return fs::exists(chk) || fs::exists(previous_path(chk));
}

}  // namespace

ArchiveSpec sweep_archive_spec(const TaskParams& model, long long series_points) {
  ArchiveSpec s;
  s.model = model;
  s.series_points = series_points;
  s.build = provenance();
  s.layout = output_layout(model);
  return s;
}

SweepSetup prepare_sweep(const std::vector<PlannedTask>& plan, const TaskParams& model,
                         const SweepFiles& files, const SweepSetupOptions& o) {
  const ArchiveSpec spec = sweep_archive_spec(model, o.series_points);
  const std::string& path = files.archive;
  make_folder(files.task_dir);
  std::vector<ArchiveTask> planned;
  for (const PlannedTask& t : plan) planned.push_back(archive_task(t.key, t.params));
  SweepSetup s;

  if (!fs::exists(path)) {
    // A new sweep, or a lost archive: whatever the task folder holds is taken in.
    s.filled = rebuild_archive(path, files.task_dir, spec, planned);
    s.created = true;
  } else {
    ArchiveHeader h;
    try {
      h = read_archive_header(path);
    } catch (const Error& e) {
      throw Error(std::string(e.what()) + ". The per-task files in '" + files.task_dir +
                  "' hold every result: move the archive aside and run the sweep again (or "
                  "sphero-archive rebuild) to recreate it from them");
    }
    const std::string diff = spec.difference(h.spec);
    if (!diff.empty())
      throw Error("archive '" + path + "': refusing to continue with other model options: " + diff +
                  " (another archive name, -output, starts another sweep)");
    const std::string other = build_difference(h.spec.build, spec.build);
    if (!other.empty() && !o.accept_other_build)
      throw Error("archive '" + path +
                  "': created by another build: " + describe_build(h.spec.build) + ", this is " +
                  describe_build(spec.build) + " (" + other +
                  "); results are bit-for-bit reproducible only within one build. Run the build "
                  "that created it, or give -accept_other_build to continue anyway");
    std::map<std::string, std::size_t> have;
    for (std::size_t k = 0; k < h.tasks.size(); ++k) have[h.tasks[k].key] = k;
    std::vector<ArchiveTask> added;
    for (std::size_t k = 0; k < plan.size(); ++k) {
      const auto it = have.find(plan[k].key);
      if (it == have.end()) {
        added.push_back(planned[k]);
        continue;
      }
      const ArchiveTask& a = h.tasks[it->second];
      if (a.strain != plan[k].params.strain)
        throw Error("archive '" + path + "': task " + a.key + " has -strain " + to_text(a.strain) +
                    " in the archive but " + to_text(plan[k].params.strain) +
                    " in this sweep (a task's strain cannot change within an archive)");
    }
    if (!added.empty()) {
      // Grown into a new file next to the old one: the old slots first, copied whole, then the new
      // tasks; renamed into place (the old file kept as .prev).
      std::vector<ArchiveTask> rows = h.tasks;
      rows.insert(rows.end(), added.begin(), added.end());
      const std::string grown = temp_path(path);
      create_archive(grown, spec, rows);
      {
        ArchiveWriter w(grown, MPI_COMM_SELF);
        w.copy_slots_from(path, 0);
        w.close();
      }
      std::remove(previous_path(grown).c_str());
      commit_temp_file(path, "archive", /*keep_previous=*/true);
      s.added = added.size();
    }
  }

  // Bring the slots up to date with the task files.
  ArchiveWriter w(path, MPI_COMM_SELF);
  std::map<std::string, std::size_t> slot_of;
  for (std::size_t k = 0; k < w.slots(); ++k) slot_of[w.header().tasks[k].key] = k;
  s.others = w.slots() >= plan.size() ? w.slots() - plan.size() : 0;
  s.slot.resize(plan.size());
  s.steps_done.assign(plan.size(), 0);
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const std::size_t slot = slot_of.at(plan[k].key);
    s.slot[k] = slot;
    ArchiveTask row = w.header().tasks[slot];
    if (row.state == TaskState::Finished) {
      ++s.finished;
      s.steps_done[k] = row.total_steps;
      continue;
    }
    const std::string result = task_result_path(files.task_dir, plan[k].key);
    // The steps done as last recorded: only the scheduler's cost estimate uses them (reading
    // every checkpoint of a large sweep at each start would cost minutes); the task's session
    // resumes from its checkpoint itself.
    const long long done = row.steps;
    s.steps_done[k] = done;
    if (fs::exists(result) && fs::exists(result + ".final.txt")) {
      try {
        const TaskResult r = read_task_result(result, result + ".final.txt");
        if (r.params.model_difference(plan[k].params).empty() &&
            r.params.strain == plan[k].params.strain &&
            r.output.info.steps == plan[k].params.total_steps()) {
          w.write_output(slot, r.output);
          row.state = TaskState::Finished;
          row.steps = r.output.info.steps;
          row.samples = (long long)r.output.series.rows();
          row.message = "";
          row.updated = unix_seconds();
          w.write_task(slot, row);
          ++s.filled;
          ++s.finished;
          continue;
        }
      } catch (const IoError&) {
        throw;
      } catch (const Error&) {
        // A damaged result: the task's session writes it again from its finished checkpoint.
      }
    }
    if (row.state == TaskState::Failed && !o.retry_failed) {
      ++s.failed;
      continue;
    }
    // Running in the archive means a job that was killed: it resumes from its checkpoint.
    const TaskState state = has_checkpoint(result) ? TaskState::Stopped : TaskState::Pending;
    if (row.state != state) {
      row.state = state;
      row.updated = unix_seconds();
      w.write_task(slot, row);
    }
    s.to_run.push_back(k);
  }
  w.touch(unix_seconds());
  w.close();
  return s;
}

}  // namespace sphero
