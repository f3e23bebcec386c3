#include "sphero/app/sweep_program.hpp"

#include <mpi.h>
#include <petscsys.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "sphero/app/petsc_options.hpp"
#include "sphero/app/signals.hpp"
#include "sphero/app/sweep_options.hpp"
#include "sphero/app/sweep_setup.hpp"
#include "sphero/app/task_session.hpp"
#include "sphero/core/error.hpp"
#include "sphero/core/wall_clock.hpp"
#include "sphero/io/archive.hpp"
#include "sphero/run/speed_probe.hpp"
#include "sphero/sweep/dry_run_table.hpp"
#include "sphero/sweep/scheduler.hpp"
#include "sphero/sweep/task_cost.hpp"

namespace sphero {
namespace {

using Clock = std::chrono::steady_clock;

const char* kHelp =
    "sphero-sweep: a sweep of sheared spherocylinder tasks (every alpha, phi, gdot, seed of the\n"
    "lists) on MPI into one HDF5 archive: mpirun -np P sphero-sweep <options>. Rank 0\n"
    "schedules, the other ranks run tasks. Run the same command again to continue a sweep that\n"
    "was stopped or killed; a sweep with more values extends its archive. Without any option it\n"
    "runs a small built-in sweep.\n";

// ---- options ---------------------------------------------------------------------------------

struct SweepOptions {
  std::string output = "sphero_sweep.h5";
  std::string task_dir;  // default <output>.tasks
  PetscBool dry_run = PETSC_FALSE;
  PetscReal checkpoint_every = 900;
  PetscReal progress_every = 60;
  PetscReal max_hours = 0;
  PetscInt archive_series = 500;
  PetscBool retry_failed = PETSC_FALSE;
  PetscBool accept_other_build = PETSC_FALSE;
  PetscReal speed_ns = 0;
  PetscInt ranks = 0;
};

PetscErrorCode declare(SweepOptions* o) {
  char out[PETSC_MAX_PATH_LEN], dir[PETSC_MAX_PATH_LEN];
  std::snprintf(out, sizeof out, "%s", o->output.c_str());
  dir[0] = '\0';
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, nullptr, "Files, schedule and stops of sphero-sweep",
                    "sphero");
  PetscCall(
      PetscOptionsString("-output", "The sweep's HDF5 archive", "", out, out, sizeof out, nullptr));
  PetscCall(PetscOptionsString("-task_dir",
                               "Folder of the per-task results, final configurations and "
                               "checkpoints (default <output>.tasks)",
                               "", dir, dir, sizeof dir, nullptr));
  PetscCall(PetscOptionsBool("-dry_run",
                             "Print the task table with estimated costs and the expected wall "
                             "time, then stop without writing anything",
                             "", o->dry_run, &o->dry_run, nullptr));
  PetscCall(PetscOptionsReal("-checkpoint_every",
                             "Wall-clock seconds between checkpoints of each running task", "",
                             o->checkpoint_every, &o->checkpoint_every, nullptr));
  PetscCall(PetscOptionsReal("-progress_every", "Wall-clock seconds between progress lines", "",
                             o->progress_every, &o->progress_every, nullptr));
  PetscCall(PetscOptionsReal("-max_hours",
                             "Stop (checkpoint every running task, exit 75) after this many hours "
                             "of wall time (0: no limit)",
                             "", o->max_hours, &o->max_hours, nullptr));
  PetscCall(PetscOptionsInt("-archive_series",
                            "Rows of each task's time series kept in the archive (every k-th "
                            "sample; the task's result file has them all)",
                            "", o->archive_series, &o->archive_series, nullptr));
  PetscCall(PetscOptionsBool("-retry_failed", "Run tasks that failed before again", "",
                             o->retry_failed, &o->retry_failed, nullptr));
  PetscCall(PetscOptionsBool("-accept_other_build",
                             "Continue an archive and checkpoints written by another build", "",
                             o->accept_other_build, &o->accept_other_build, nullptr));
  PetscCall(PetscOptionsReal("-speed_ns",
                             "Speed assumed by -dry_run, ns per particle-step (0: measure this "
                             "build here)",
                             "", o->speed_ns, &o->speed_ns, nullptr));
  PetscCall(PetscOptionsInt("-ranks",
                            "Ranks assumed by -dry_run for the expected wall time (0: this run's)",
                            "", o->ranks, &o->ranks, nullptr));
  PetscOptionsEnd();
  o->output = out;
  o->task_dir = dir[0] ? dir : o->output + ".tasks";
  PetscFunctionReturn(0);
}

SweepOptions read_options(const SweepOptions& defaults) {
  require_numbers({"-checkpoint_every", "-progress_every", "-max_hours", "-speed_ns"},
                  {"-archive_series", "-ranks"});
  SweepOptions o = defaults;
  petsc_check(declare(&o), "sweep program options");
  const auto refuse = [](const char* name, double v, const char* range) {
    throw Error(std::string("option ") + name + " " + to_text(v) + " is out of range: allowed " +
                range);
  };
  if (!(o.checkpoint_every > 0)) refuse("-checkpoint_every", o.checkpoint_every, "> 0 seconds");
  if (!(o.progress_every > 0)) refuse("-progress_every", o.progress_every, "> 0 seconds");
  if (!(o.max_hours >= 0)) refuse("-max_hours", o.max_hours, ">= 0 (0: no limit)");
  if (!(o.archive_series >= 0 && o.archive_series <= 1000000))
    refuse("-archive_series", double(o.archive_series), "0 .. 1000000");
  if (!(o.speed_ns >= 0)) refuse("-speed_ns", o.speed_ns, ">= 0 (0: measure)");
  if (!(o.ranks >= 0)) refuse("-ranks", double(o.ranks), ">= 0 (0: this run's)");
  if (o.output.empty()) throw Error("option -output is empty: a file name is needed");
  return o;
}

// ---- text ------------------------------------------------------------------------------------

void say(const char* format, ...) __attribute__((format(printf, 1, 2)));
void say(const char* format, ...) {
  std::printf("sphero-sweep: ");
  va_list ap;
  va_start(ap, format);
  std::vprintf(format, ap);
  va_end(ap);
  std::printf("\n");
  std::fflush(stdout);
}

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec) + double(u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_stime.tv_usec);
}

// ---- messages between rank 0 and the workers ---------------------------------------------------

constexpr int kTagToMaster = 11, kTagToWorker = 12;

enum class Kind : std::int32_t { Ready, Progress, Done, Assign, Stop, NoMore };

// One fixed-size message each way (a few hundred bytes: sent eagerly, never blocks the sender).
struct Message {
  Kind kind = Kind::Ready;
  std::int32_t status = 0;  // SessionStatus of a Done
  std::int32_t signal = 0;  // a stop signal the worker caught
  std::int32_t resumed = 0;
  std::int64_t task = -1;  // plan index
  std::int64_t slot = -1;
  std::int64_t steps = 0;      // steps of the task done
  std::int64_t steps_run = 0;  // Progress: since the last report; Done: by this session
  std::int64_t samples = 0;
  double seconds = 0;  // Progress: since the last report; Done: of the session
  char text[464] = {};

  void set_text(const std::string& s) { std::snprintf(text, sizeof text, "%s", s.c_str()); }
};
static_assert(sizeof(Message) % 8 == 0);

void send(const Message& m, int to, int tag) {
  MPI_Send(&m, int(sizeof m), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

// Waits for a message without spinning: MPI's blocking receive polls a core at 100%, which a
// rank that mostly waits (the master, an idle worker) must not do. Sleeps grow from 1 ms to
// `max_sleep_ms` while nothing comes; `tick` runs between looks and may end the wait (false).
template <class Tick>
bool polite_receive(int source, int tag, Message& m, int& from, int max_sleep_ms, Tick tick) {
  int sleep_ms = 1;
  while (true) {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, &st);
    if (flag) {
      MPI_Recv(&m, int(sizeof m), MPI_BYTE, st.MPI_SOURCE, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      from = st.MPI_SOURCE;
      return true;
    }
    if (!tick()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
    sleep_ms = std::min(max_sleep_ms, 2 * sleep_ms);
  }
}

// A barrier that sleeps instead of spinning (workers that finish early wait here for the
// longest task).
void polite_barrier() {
  MPI_Request r;
  MPI_Ibarrier(MPI_COMM_WORLD, &r);
  int done = 0, sleep_ms = 1;
  while (true) {
    MPI_Test(&r, &done, MPI_STATUS_IGNORE);
    if (done) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
    sleep_ms = std::min(100, 2 * sleep_ms);
  }
}

// ---- running one task (a worker, or rank 0 alone)
// ------------------------------------------------

struct TaskContext {
  const std::vector<PlannedTask>* plan;
  const SweepOptions* opt;
};

Message progress_message(std::size_t task, long long steps, long long steps_run, double seconds) {
  Message p;
  p.kind = Kind::Progress;
  p.task = std::int64_t(task);
  p.steps = steps;
  p.steps_run = steps_run;
  p.seconds = seconds;
  return p;
}

// Reports progress of the running task every `every` seconds through `report`.
class WorkerEvents : public SessionEvents {
 public:
  WorkerEvents(std::string key, std::function<void(long long, long long, double)> report)
      : key_(std::move(key)), report_(std::move(report)) {}
  // A damaged checkpoint that fell back to the previous one, say: in the job's log at once.
  void warning(const std::string& text) override {
    int rank = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    std::fprintf(stderr, "sphero-sweep: rank %d: task %s: warning: %s\n", rank, key_.c_str(),
                 text.c_str());
    std::fflush(stderr);
  }
  void progress(const TaskRun& run, long long steps_run, double seconds) override {
    report_(run.integrator().steps(), steps_run - last_steps_, seconds - last_seconds_);
    last_steps_ = steps_run;
    last_seconds_ = seconds;
  }

 private:
  std::string key_;
  std::function<void(long long, long long, double)> report_;
  long long last_steps_ = 0;
  double last_seconds_ = 0;
};

// Runs task `k` through the task session and, when it finished, writes its rows; the outcome as
// a Done message.
Message run_task(const TaskContext& ctx, std::size_t k, std::size_t slot, ArchiveWriter& archive,
                 const StopCheck& stop, WorkerEvents& events) {
  const PlannedTask& t = (*ctx.plan)[k];
  const SweepOptions& o = *ctx.opt;
  SessionOptions so;
  so.checkpoint_every = o.checkpoint_every;
  so.progress_every = std::min<double>(10, o.progress_every);
  so.series_every = 1;
  so.accept_other_build = o.accept_other_build == PETSC_TRUE;
  const TaskFiles files = TaskFiles::next_to(task_result_path(o.task_dir, t.key));
  SessionResult r = TaskSession(t.params, files, so).run(stop, &events);
  Message m;
  m.kind = Kind::Done;
  m.task = std::int64_t(k);
  m.slot = std::int64_t(slot);
  m.steps = r.steps;
  m.steps_run = r.steps_run;
  m.seconds = r.wall_seconds;
  m.resumed = r.resumed ? 1 : 0;
  if (r.status == SessionStatus::Finished) {
    m.samples = std::int64_t(r.output->series.rows());
    try {
      archive.write_output(slot, *r.output);
    } catch (const Error& e) {
      // The task's own files are complete; the next start fills its slot from them.
      r.status = SessionStatus::IoFailure;
      r.message = e.what();
    }
  }
  m.status = std::int32_t(r.status);
  m.set_text(r.message);
  return m;
}

// ---- rank 0 ------------------------------------------------------------------------------------

class Master {
 public:
  Master(const std::vector<PlannedTask>& plan, const SweepSetup& setup, ArchiveWriter& archive,
         const SweepOptions& opt, int workers)
      : plan_(plan),
        setup_(setup),
        archive_(archive),
        opt_(opt),
        workers_(workers),
        sched_(scheduler_tasks(), guess_speed(), Scheduler::Order::longest_first) {
    for (std::size_t k = 0; k < plan.size(); ++k)
      rows_.push_back(archive.header().tasks[setup.slot[k]]);
    t0_ = Clock::now();
    if (opt.max_hours > 0)
      deadline_ = t0_ + std::chrono::duration_cast<Clock::duration>(
                            std::chrono::duration<double>(3600.0 * opt.max_hours));
    busy_.assign(std::size_t(workers) + 1, -1);
    reported_.assign(plan.size(), 0);
  }

  // The master of a run with workers: hands out tasks until none is left or a stop is asked for.
  void run_with_workers() {
    std::size_t active = std::size_t(workers_);
    std::deque<int> idle;
    while (active > 0) {
      Message m;
      int from = 0;
      const bool got = polite_receive(MPI_ANY_SOURCE, kTagToMaster, m, from, 100, [&] {
        look_around();
        return false;  // one look per wake-up, then back here
      });
      if (got) {
        if (m.kind == Kind::Progress) {
          on_progress(m);
          continue;
        }
        if (m.kind == Kind::Done) on_done(m, from);
        idle.push_back(from);
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms_));
        sleep_ms_ = std::min(100, 2 * sleep_ms_);
        continue;
      }
      sleep_ms_ = 1;
      // Hand out work to every idle worker, or let it go when nothing will come any more.
      while (!idle.empty()) {
        const int w = idle.front();
        const std::optional<std::size_t> next = stopping() ? std::nullopt : sched_.next();
        if (next) {
          idle.pop_front();
          assign(w, *next);
          continue;
        }
        if (!stopping() && sched_.counts().running > 0) break;  // work may come back
        idle.pop_front();
        Message bye;
        bye.kind = Kind::NoMore;
        send(bye, w, kTagToWorker);
        --active;
      }
    }
  }

  // Rank 0 alone: runs the tasks itself, one after another.
  void run_alone() {
    const StopCheck stop = [&] {
      look_around();
      return stop_reason_;
    };
    while (!stopping()) {
      const std::optional<std::size_t> next = sched_.next();
      if (!next) break;
      const std::size_t k = *next;
      WorkerEvents events(plan_[k].key, [&](long long steps, long long run, double s) {
        on_progress(progress_message(k, steps, run, s));
      });
      mark_running(k, 0);
      const TaskContext ctx{&plan_, &opt_};
      on_done(run_task(ctx, k, setup_.slot[k], archive_, stop, events), 0);
    }
  }

  // The exit code and the last lines of the log.
  int finish() {
    line();
    const Scheduler::Counts& c = sched_.counts();
    const double wall = seconds();
    const double cpu = cpu_seconds() - cpu0_;
    const std::size_t finished = c.finished + setup_.finished, failed = c.failed + setup_.failed;
    say("master (rank 0) used %.2f%% of a core over %s (%.3g s of CPU)",
        wall > 0 ? 100 * cpu / wall : 0.0, format_duration(wall).c_str(), cpu);
    if (io_failed_) {
      say("stopped: a write failed (%s). Free space and run the same command again to continue",
          io_message_.c_str());
      return kSweepIoError;
    }
    if (finished + failed < plan_.size()) {
      say("stopped (%s): %zu of %zu tasks finished, %zu failed; every running task wrote its "
          "checkpoint. Run the same command again to continue",
          stop_reason_.c_str(), finished, plan_.size(), failed);
      return kSweepInterrupted;
    }
    if (failed > 0) {
      say("done with failures: %zu of %zu tasks finished, %zu failed (messages in %s, "
          "/tasks/message; -retry_failed runs them again)",
          finished, plan_.size(), failed, opt_.output.c_str());
      return kSweepSomeFailed;
    }
    say("done: all %zu tasks finished; archive %s", plan_.size(), opt_.output.c_str());
    return kSweepOk;
  }

  // Stops everything: asked by a signal on rank 0 or a worker, -max_hours, or a failed write.
  void stop(const std::string& why) {
    if (stopping()) return;
    stop_reason_ = why;
    sched_.stop();
    say("%s: stopping: the running tasks checkpoint and stop", why.c_str());
    Message s;
    s.kind = Kind::Stop;
    for (int w = 1; w <= workers_; ++w)
      if (busy_[std::size_t(w)] >= 0) send(s, w, kTagToWorker);
  }

 private:
  std::vector<Scheduler::Task> scheduler_tasks() const {
    std::vector<Scheduler::Task> t;
    for (const std::size_t k : setup_.to_run) {
      const TaskParams& p = plan_[k].params;
      t.push_back(
          {k, p.N, std::max(0LL, p.total_steps() - setup_.steps_done[k]), to_text(p.alpha)});
    }
    return t;
  }
  // The speed measured by earlier jobs of this sweep, if any (their tasks' mean), else a guess.
  double guess_speed() const {
    double sum = 0, n = 0;
    for (const ArchiveTask& t : archive_.header().tasks)
      if (t.ns_per_particle_step > 0 && std::isfinite(t.ns_per_particle_step))
        sum += t.ns_per_particle_step, n += 1;
    return n > 0 ? sum / n : 50.0;
  }
  bool stopping() const { return !stop_reason_.empty(); }
  double seconds() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }

  void look_around() {
    if (!stopping()) {
      if (stop_requested()) stop("signal " + std::to_string(stop_signal()) + " on rank 0");
      if (deadline_ && Clock::now() >= *deadline_)
        stop("-max_hours " + to_text(opt_.max_hours) + " reached");
    }
    if (std::chrono::duration<double>(Clock::now() - t_line_).count() >= opt_.progress_every)
      line();
  }

  void line() {
    t_line_ = Clock::now();
    const Scheduler::Counts& c = sched_.counts();
    const double s = seconds();
    const double rate = s > 0 ? particle_steps_ / s : 0;
    say("%s: tasks %zu finished, %zu running, %zu failed, %zu to run of %zu; %.3g "
        "particle-steps/s on %d worker%s; left about %s",
        local_clock_text().c_str(), c.finished + setup_.finished, c.running,
        c.failed + setup_.failed, c.pending, plan_.size(), rate, workers_, workers_ == 1 ? "" : "s",
        format_duration(sched_.time_left(std::size_t(std::max(1, workers_)))).c_str());
  }

  void mark_running(std::size_t k, int worker) {
    ArchiveTask& r = rows_[k];
    r.state = TaskState::Running;
    r.attempts += 1;
    r.message = worker > 0 ? "running on rank " + std::to_string(worker) : "running";
    r.updated = unix_seconds();
    write_row(k);
  }

  void assign(int worker, std::size_t k) {
    busy_[std::size_t(worker)] = std::int64_t(k);
    mark_running(k, worker);
    Message m;
    m.kind = Kind::Assign;
    m.task = std::int64_t(k);
    m.slot = std::int64_t(setup_.slot[k]);
    send(m, worker, kTagToWorker);
  }

  void write_row(std::size_t k) {
    try {
      archive_.write_task(setup_.slot[k], rows_[k]);
      archive_.touch(unix_seconds());
    } catch (const Error& e) {
      if (!io_failed_) {
        io_failed_ = true;
        io_message_ = e.what();
        stop("a write to the archive failed");
      }
    }
  }

  void on_progress(const Message& m) {
    const std::size_t k = std::size_t(m.task);
    particle_steps_ += double(m.steps_run) * double(plan_[k].params.N);
    reported_[k] += m.steps_run;
    if (m.steps_run > 0 && m.seconds > 0) sched_.report(k, m.steps_run, m.seconds);
    rows_[k].steps = m.steps;
  }

  void on_done(const Message& m, int worker) {
    const std::size_t k = std::size_t(m.task);
    if (worker > 0) busy_[std::size_t(worker)] = -1;
    const TaskParams& p = plan_[k].params;
    particle_steps_ += double(m.steps_run - reported_[k]) * double(p.N);
    reported_[k] = 0;
    ArchiveTask& r = rows_[k];
    r.steps = m.steps;
    r.wall_seconds += m.seconds;
    if (m.steps_run > 0 && m.seconds > 0)
      r.ns_per_particle_step = 1e9 * m.seconds / (double(m.steps_run) * double(p.N));
    r.updated = unix_seconds();
    const std::string text = m.text;
    switch (SessionStatus(m.status)) {
      case SessionStatus::Finished:
        r.state = TaskState::Finished;
        r.samples = m.samples;
        r.message = "";
        sched_.finish(k);
        break;
      case SessionStatus::Interrupted:
        r.state = m.steps > 0 ? TaskState::Stopped : TaskState::Pending;
        r.message = text;
        sched_.interrupt(k, std::max(0LL, p.total_steps() - (long long)m.steps));
        break;
      case SessionStatus::Failed:
      case SessionStatus::Refused:
        r.state = TaskState::Failed;
        r.message = text;
        sched_.fail(k, text);
        say("task %s failed: %s", plan_[k].key.c_str(), text.c_str());
        break;
      case SessionStatus::IoFailure:
        r.state = m.steps > 0 ? TaskState::Stopped : TaskState::Pending;
        r.message = text;
        sched_.interrupt(k, std::max(0LL, p.total_steps() - (long long)m.steps));
        if (!io_failed_) {
          io_failed_ = true;
          io_message_ = text;
        }
        stop("task " + plan_[k].key + ": a write failed");
        break;
    }
    write_row(k);
    if (m.signal > 0)
      stop("signal " + std::to_string(m.signal) + " on rank " + std::to_string(worker));
  }

  const std::vector<PlannedTask>& plan_;
  const SweepSetup& setup_;
  ArchiveWriter& archive_;
  const SweepOptions& opt_;
  int workers_;
  Scheduler sched_;
  std::vector<ArchiveTask> rows_;
  std::vector<std::int64_t> busy_;
  std::vector<long long> reported_;  // steps of the running session reported so far
  Clock::time_point t0_, t_line_ = Clock::now();
  std::optional<Clock::time_point> deadline_;
  std::string stop_reason_;
  bool io_failed_ = false;
  std::string io_message_;
  double particle_steps_ = 0;
  double cpu0_ = cpu_seconds();
  int sleep_ms_ = 1;
};

// ---- the other ranks
// -----------------------------------------------------------------------------

void worker(const std::vector<PlannedTask>& plan, ArchiveWriter& archive, const SweepOptions& o) {
  bool stop_asked = false;
  // A Stop from rank 0 while a task runs (the only message rank 0 sends to a busy worker).
  const auto stop_message = [&] {
    int flag = 0;
    MPI_Iprobe(0, kTagToWorker, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
    if (!flag) return;
    Message m;
    MPI_Recv(&m, int(sizeof m), MPI_BYTE, 0, kTagToWorker, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (m.kind == Kind::Stop) stop_asked = true;
  };
  const StopCheck stop = [&]() -> std::string {
    if (stop_requested()) return "signal " + std::to_string(stop_signal());
    stop_message();
    return stop_asked ? "stop asked by rank 0" : "";
  };
  Message ready;
  ready.kind = Kind::Ready;
  send(ready, 0, kTagToMaster);
  const TaskContext ctx{&plan, &o};
  while (true) {
    Message m;
    int from = 0;
    polite_receive(0, kTagToWorker, m, from, 20, [] { return true; });
    if (m.kind == Kind::Stop) {
      stop_asked = true;  // arrived after the task it was meant for ended: wait for the reply
      continue;
    }
    if (m.kind == Kind::NoMore) return;
    const std::size_t k = std::size_t(m.task), slot = std::size_t(m.slot);
    WorkerEvents events(plan[k].key, [&](long long steps, long long run, double s) {
      send(progress_message(k, steps, run, s), 0, kTagToMaster);
    });
    Message done = run_task(ctx, k, slot, archive, stop, events);
    done.signal = stop_requested() ? stop_signal() : 0;
    send(done, 0, kTagToMaster);
  }
}

// ---- the program -------------------------------------------------------------------------------

int rank_of_world() {
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

[[noreturn]] void abort_job(const std::string& what) {
  std::fprintf(stderr, "sphero-sweep: rank %d: %s; aborting the job\n", rank_of_world(),
               what.c_str());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, kSweepAborted);
  std::abort();
}

int dry_run(const std::vector<PlannedTask>& plan, const SweepOptions& o, int size) {
  DryRunEstimate e;
  if (o.speed_ns > 0) {
    e.ns_per_particle_step = o.speed_ns;
    e.speed_source = "-speed_ns";
  } else {
    const SpeedProbe p = probe_speed();
    e.ns_per_particle_step = p.ns_per_particle_step;
    char b[160];
    std::snprintf(b, sizeof b,
                  "speed probe of this build here: N = %lld, %lld steps, %.3g ns (chunks %.3g .. "
                  "%.3g)",
                  p.N, p.timed_steps, p.ns_per_particle_step, p.min_ns, p.max_ns);
    e.speed_source = b;
  }
  const int ranks = o.ranks > 0 ? int(o.ranks) : size;
  e.workers = std::max(1, ranks > 1 ? ranks - 1 : 1);
  // The scheduler's own list-schedule estimate, longest task first, at that speed.
  std::vector<Scheduler::Task> tasks;
  for (std::size_t k = 0; k < plan.size(); ++k)
    tasks.push_back({k, plan[k].params.N, plan[k].params.total_steps(), "all"});
  e.expected_wall_seconds =
      Scheduler(tasks, e.ns_per_particle_step).time_left(std::size_t(e.workers));
  std::fputs(format_dry_run(plan, e).c_str(), stdout);
  std::fflush(stdout);
  return kSweepOk;
}

int run_sweep(const std::vector<PlannedTask>& plan, const TaskParams& model, const SweepOptions& o,
              bool defaults) {
  const int rank = rank_of_world();
  int size = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  const int workers = size > 1 ? size - 1 : 1;

  // Rank 0 prepares the archive alone; the others learn whether to go on.
  SweepSetup setup;
  int code = kSweepOk;
  std::string refusal;
  if (rank == 0) {
    try {
      setup = prepare_sweep(
          plan, model, {o.output, o.task_dir},
          {o.archive_series, o.retry_failed == PETSC_TRUE, o.accept_other_build == PETSC_TRUE});
    } catch (const IoError& e) {
      code = kSweepIoError;
      refusal = e.what();
    } catch (const Error& e) {
      code = kSweepBadInput;
      refusal = e.what();
    }
  }
  MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
  if (code != kSweepOk) {
    if (rank == 0) std::fprintf(stderr, "sphero-sweep: %s\n", refusal.c_str());
    return code;
  }
  if (rank == 0) {
    if (defaults)
      say("no options given: the built-in default sweep (8 tasks: N = 256, alpha 0 and 1, phi "
          "0.8 and 0.85, gdot 1e-3 and 4e-4, strain 20); -help lists the options");
    say("%zu tasks: %zu finished before, %zu failed before, %zu to run on %d worker%s%s; "
        "archive %s%s, task files in %s",
        plan.size(), setup.finished, setup.failed, setup.to_run.size(), workers,
        workers == 1 ? "" : "s", size == 1 ? " (rank 0 alone)" : "", o.output.c_str(),
        setup.created ? " (new)"
        : setup.added ? (" (grown by " + std::to_string(setup.added) + " tasks)").c_str()
                      : "",
        o.task_dir.c_str());
    if (setup.filled)
      say("%zu finished tasks filled into the archive from their result files", setup.filled);
  }

  // Opened by every rank together; a rank that cannot open it would leave the others waiting in
  // the collective open, so that ends the job.
  std::optional<ArchiveWriter> opened;
  try {
    opened.emplace(o.output, MPI_COMM_WORLD);
  } catch (const Error& e) {
    abort_job(e.what());
  }
  ArchiveWriter& archive = *opened;
  int result = kSweepOk;
  try {
    if (rank == 0) {
      Master m(plan, setup, archive, o, workers);
      if (size == 1)
        m.run_alone();
      else
        m.run_with_workers();
      result = m.finish();
      archive.touch(unix_seconds());
    } else {
      worker(plan, archive, o);
    }
  } catch (const std::exception& e) {
    abort_job(e.what());
  }
  polite_barrier();
  archive.close();
  MPI_Bcast(&result, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return result;
}

}  // namespace

SweepSpec default_sweep() {
  SweepSpec s;
  s.alpha = {0, 1};
  s.phi = {0.8, 0.85};
  s.gdot = {1e-3, 4e-4};
  s.seed = {1};
  s.base.N = 256;
  s.base.strain = 20;
  s.base.transient = 5;
  s.base.sample_every = 0.02;
  return s;
}

int sweep_program(int argc, char** argv) {
  const bool defaults = argc <= 1;
  try {
    PetscSession petsc(&argc, &argv, kHelp);
    const int rank = rank_of_world();
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    try {
      SweepOptions od;
      if (defaults) od.output = "default_sweep.h5";
      const SweepSpec spec = read_sweep_options(defaults ? default_sweep() : SweepSpec{});
      const SweepOptions o = read_options(od);
      if (help_requested()) return kSweepOk;
      refuse_unused_options();
      const std::vector<PlannedTask> plan = plan_tasks(spec);
      if (o.dry_run) {
        const int code = rank == 0 ? dry_run(plan, o, size) : kSweepOk;
        MPI_Barrier(MPI_COMM_WORLD);
        return code;
      }
      return run_sweep(plan, spec.base, o, defaults);
    } catch (const Error& e) {
      // Every rank reads the same options and refuses alike; one says why.
      if (rank == 0) std::fprintf(stderr, "sphero-sweep: %s\n", e.what());
      return kSweepBadInput;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphero-sweep: %s\n", e.what());
    return kSweepBadInput;
  }
}

}  // namespace sphero
