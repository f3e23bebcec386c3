#pragma once
// The sweep archive: one HDF5 file for a whole sweep, T task slots of fixed shape.
//
// Layout (format "sphero-sweep-archive", version 2). T tasks, Q averages, M = series_points,
// N particles; every dataset has the task slot as its first index.
//   /                     attributes: format, format_version, code_version, version, compiler,
//                         build_type, build_flags, isa (the build that created it), units,
//                         created (ISO-8601 UTC), description
//   /last_update          f64 scalar: unix seconds of the last write (attribute units)
//   /parameters           attributes: the options every task shares (TaskParams::to_map() but
//                         alpha, phi, gdot, seed, strain) and series_points
//   /tasks/key            [T] fixed-length strings (64): the task key (sweep_plan.hpp)
//   /tasks/alpha, phi, gdot, strain   [T] f64;   /tasks/seed, total_steps   [T] i64
//   /tasks/status         [T] i32 (attribute meaning: 0 pending, 1 running, 2 stopped,
//                         3 finished, 4 failed)
//   /tasks/attempts, steps, samples   [T] i64;  /tasks/wall_seconds, ns_per_particle_step,
//                         updated (unix seconds)   [T] f64;   /tasks/message  [T] strings (256)
//   /averages/name        [Q] strings (64); /averages/value, error [T, Q] f64;
//                         /averages/converged [T, Q] i8; /averages/samples, block_size [T, Q] i64;
//                         /averages/tau_int, tau_int_error (strain), n_eff, strain_needed
//                         (sampled strain) [T, Q] f64 (version 2; summary.hpp says what they are)
//   /measurements/<name>  [T, n] f64, every array of a task result's /measurements
//   /series/<column>      [T, M] f64, every stride-th sample, NaN after length;
//                         /series/length, stride  [T] i64
//   /final/L, gamma       [T] f64;  /final/x, y, theta, R, A  [T, N] f64 (final configuration)
//   /run/list_builds, relax_steps [T] i64; relax_min_r_over_d, strain_done [T] f64;
//                         relax_reached [T] i8; earlier_builds [T] strings (512)
// Values of a slot that is not finished are the fill values: NaN, 0 (counts), -1 (stride).
//
// Writing. Everything is created once, up front, by one process (create_archive): contiguous
// datasets, space allocated and filled at creation. From then on the file's metadata never
// changes: the ranks of a sweep open it together with the MPI-IO driver (ArchiveWriter) and each
// writes its own rows with independent raw-data writes, the master its task-table rows, a worker
// the data rows of the task it ran. HDF5's MPI-IO driver does no data sieving and no metadata
// accumulation, so a write touches exactly the bytes of its rows (every row is one contiguous
// range) and ranks never overwrite each other. A SIGKILL of the whole job can only leave a row
// half written, and a row is marked finished only after its data are written (the per-task result
// files, written and synced before, stay the ground truth; rebuild_archive recreates it).
// Growing (more tasks) writes a new file next to the old one and renames it into place.
#include <mpi.h>

#include <cstddef>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sphero/core/provenance.hpp"
#include "sphero/run/output_layout.hpp"
#include "sphero/run/task_output.hpp"
#include "sphero/run/task_params.hpp"

namespace sphero {

// Version 2 added /averages/tau_int, tau_int_error, n_eff, strain_needed and changed what
// converged means (summary.hpp). A version-1 archive is refused with a message that says so: its
// datasets cannot hold the new columns, and its flags mean the old rule.
inline constexpr int kArchiveFormatVersion = 2;

enum class TaskState : int { Pending = 0, Running = 1, Stopped = 2, Finished = 3, Failed = 4 };
const char* to_string(TaskState s);

// One row of the task table.
struct ArchiveTask {
  std::string key;
  double alpha = 0, phi = 0, gdot = 0, strain = 0;
  long long seed = 0;
  long long total_steps = 0;
  TaskState state = TaskState::Pending;
  long long attempts = 0, steps = 0, samples = 0;
  double wall_seconds = 0;  // summed over attempts
  double ns_per_particle_step = 0;
  double updated = 0;   // unix seconds
  std::string message;  // why it failed or stopped
};

// What fixes an archive's shape and meaning.
struct ArchiveSpec {
  TaskParams model;  // the shared options; alpha, phi, gdot, seed and strain are per task
  long long series_points = 500;
  Provenance build;
  OutputLayout layout;  // output_layout(model)

  // Empty when `other` describes the same sweep model (shared options, series_points); else a
  // message naming the first difference, "-N is 256 but the archive has 1024".
  std::string difference(const ArchiveSpec& other) const;
};

// The task-table row of a planned task (pending).
ArchiveTask archive_task(const std::string& key, const TaskParams& p);

// Creates `path` (replacing it atomically: written as <path>.tmp, renamed into place, the old
// file kept as <path>.prev) with one slot per task, in this order. One process. Throws IoError
// when it cannot be written, Error for a key or message that does not fit.
void create_archive(const std::string& path, const ArchiveSpec& spec,
                    const std::vector<ArchiveTask>& tasks);

// Reading, one process (no MPI-IO: safe while a sweep writes the file).
struct ArchiveHeader {
  ArchiveSpec spec;
  std::vector<ArchiveTask> tasks;
  std::string created;
  double last_update = 0;
};
// Throws Error naming the file and what is wrong: not HDF5, not an archive of ours, another
// format version, a damaged or missing part.
ArchiveHeader read_archive_header(const std::string& path);
// One slot's data (the series as stored: every stride-th sample); slot must be finished.
TaskOutput read_archive_output(const std::string& path, std::size_t slot);
// Every row-indexed dataset of the archive by path ("series/z", "tasks/status", ...), as doubles
// (strings and integers converted) for comparisons and tools.
std::map<std::string, std::vector<double>> read_archive_numbers(const std::string& path);

// Collective over `comm` (MPI_COMM_WORLD for a sweep, MPI_COMM_SELF for one process): opens an
// existing archive read-write with the MPI-IO driver. Every write is independent (one rank, no
// matching call on the others); open and close are collective.
class ArchiveWriter {
 public:
  ArchiveWriter(const std::string& path, MPI_Comm comm);
  ~ArchiveWriter();  // closes (collectively) if close() was not called
  ArchiveWriter(const ArchiveWriter&) = delete;
  ArchiveWriter& operator=(const ArchiveWriter&) = delete;

  const ArchiveHeader& header() const { return header_; }
  std::size_t slots() const { return header_.tasks.size(); }

  // The task-table row of a slot (its static columns, key and parameters, are not rewritten).
  void write_task(std::size_t slot, const ArchiveTask& t);
  // A finished task's data: averages, measurements, the series down-sampled to at most M rows,
  // the final configuration, the run facts. Throws Error when the output does not have the
  // archive's layout (another model), IoError when the write fails.
  void write_output(std::size_t slot, const TaskOutput& out);
  // Copies every row of the slots of the archive `src` (same spec) into slots
  // first .. first + count - 1 of this one; count = src's slot count.
  void copy_slots_from(const std::string& src, std::size_t first);
  void touch(double unix_seconds);  // /last_update
  void close();                     // collective; reports a failed close

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ArchiveHeader header_;
  std::string path_;
};

// A sweep archive with every task found in `task_dir`: a finished result file (<key>.h5 and its
// final configuration <key>.h5.final.txt) fills a finished slot; a checkpoint alone gives a
// stopped slot at its step. Plus `planned` tasks not found there (pending). Written atomically to
// `path`. Returns the number of finished tasks it filled. For a damaged or lost archive.
std::size_t rebuild_archive(const std::string& path, const std::string& task_dir,
                            const ArchiveSpec& spec, const std::vector<ArchiveTask>& planned);

// One archive of the tasks of several (shards of one sweep run as separate jobs): every slot of
// every input, in order. Refused, naming the files and the difference: inputs of another model or
// series length, of another build (unless accept_other_build), a task in two inputs, an output
// that is one of the inputs. Written atomically.
void merge_archives(const std::string& out, const std::vector<std::string>& inputs,
                    bool accept_other_build = false);

// The files of a sweep task in its task folder.
std::string task_result_path(const std::string& task_dir, const std::string& key);

}  // namespace sphero
