#include "sphero/app/task_session.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <utility>

#include "sphero/core/error.hpp"
#include "sphero/io/atomic_file.hpp"
#include "sphero/io/checkpoint.hpp"
#include "sphero/io/config_text.hpp"
#include "sphero/io/result_file.hpp"
#include "sphero/run/config_check.hpp"

namespace sphero {

TaskFiles TaskFiles::next_to(const std::string& result) {
  return {result, result + ".chk", result + ".final.txt", ""};
}

const char* to_string(SessionStatus s) {
  switch (s) {
    case SessionStatus::Finished:
      return "finished";
    case SessionStatus::Interrupted:
      return "interrupted";
    case SessionStatus::Failed:
      return "failed";
    case SessionStatus::Refused:
      return "refused";
    case SessionStatus::IoFailure:
      return "I/O failure";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;

bool exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

// Empty when the folder of `path` exists and can be written; else why not. Checked before any
// work, so that a typo in a path costs nothing (the run would otherwise fail at its first write).
std::string unwritable_folder(const std::string& what, const std::string& path) {
  const std::string dir = directory_of(path);
  struct stat st {};
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
    return what + " '" + path + "': the folder '" + dir + "' does not exist";
  if (::access(dir.c_str(), W_OK) != 0)
    return what + " '" + path + "': cannot write in the folder '" + dir +
           "': " + std::strerror(errno);
  return "";
}

// One call of TaskSession::run.
class Life {
 public:
  Life(const TaskParams& p, const TaskFiles& f, const SessionOptions& o, const Provenance& b,
       const StopCheck& stop, SessionEvents* ev)
      : p_(p), f_(f), o_(o), build_(b), stop_(stop), ev_(ev ? ev : &quiet_) {}

  SessionResult run() {
    t0_ = Clock::now();
    try {
      if (!start()) return end();
      if (!shear()) return end();
      finish();
    } catch (const IoError& e) {
      set(SessionStatus::IoFailure, e.what());
    }
    return end();
  }

 private:
  // ---- outcome ----
  void set(SessionStatus s, std::string message) {
    r_.status = s;
    r_.message = std::move(message);
  }
  SessionResult end() {
    r_.wall_seconds = seconds();
    if (run_) {
      r_.steps = run_->integrator().steps();
      r_.steps_run = r_.steps - steps0_;
    }
    return std::move(r_);
  }
  double seconds() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }
  std::string stop_reason() const { return stop_ ? stop_() : std::string(); }

  // ---- start or resume; false: the session ends here ----
  bool start() {
    try {
      p_.validate();
      p_.validate_box();
    } catch (const Error& e) {
      return refuse(e.what());
    }
    for (const auto& [what, path] :
         {std::pair<const char*, const std::string*>{"result file", &f_.result},
          {"checkpoint", &f_.checkpoint},
          {"final configuration", &f_.final_config}}) {
      const std::string why = unwritable_folder(what, *path);
      if (!why.empty()) return refuse(why);
    }
    if (o_.restart && (exists(f_.checkpoint) || exists(previous_path(f_.checkpoint))))
      if (!resume()) return false;
    if (!run_) {
      if (const std::string why = stop_reason(); !why.empty()) {
        set(SessionStatus::Interrupted, why + ": stopped before the task started; nothing to save");
        return false;
      }
      if (!fresh_start()) return false;
    }
    steps0_ = run_->integrator().steps();
    return true;
  }

  bool refuse(const std::string& why) {
    set(SessionStatus::Refused, why);
    return false;
  }

  bool resume() {
    std::optional<Checkpoint> ck;
    try {
      std::string warning;
      ck = find_checkpoint(f_.checkpoint, &warning);
      if (!warning.empty()) ev_->warning(warning);
    } catch (const Error& e) {
      return refuse(e.what());
    }
    if (!ck) return true;
    const std::string at = "checkpoint '" + f_.checkpoint + "': ";
    const std::string diff = ck->params.model_difference(p_);
    if (!diff.empty())
      return refuse(at + "refusing to continue with other model options: " + diff +
                    " (remove the checkpoint to start anew)");
    if (p_.total_steps() < ck->state.dyn.step)
      return refuse(at + "-strain " + to_text(p_.strain) + " is below the strain already done (" +
                    to_text(ck->state.dyn.strain) + ")");
    const std::string other = build_difference(ck->provenance, build_);
    earlier_builds_ = ck->earlier_builds;
    if (!other.empty()) {
      const std::string both = "it was written by " + describe_build(ck->provenance) +
                               ", this is " + describe_build(build_) + " (" + other + ")";
      if (!o_.accept_other_build)
        return refuse(at + "written by another build: " + both +
                      "; results are bit-for-bit reproducible only within one build. Run the "
                      "build that wrote it, or give -accept_other_build to continue anyway "
                      "(recorded in the result)");
      ev_->warning(at + "continuing a checkpoint of another build (-accept_other_build): " + both);
      const std::string line = describe_build(ck->provenance);
      if (earlier_builds_.find(line) == std::string::npos)
        earlier_builds_ += (earlier_builds_.empty() ? "" : "\n") + line;
    }
    try {
      run_.emplace(p_, ck->state);
    } catch (const Error& e) {
      return refuse(at + e.what());
    }
    r_.resumed = true;
    ev_->resumed(f_.checkpoint, ck->state.dyn.step, ck->state.dyn.strain);
    return true;
  }

  bool fresh_start() {
    std::string why;  // the reason the relaxation was stopped for
    const auto stop = [this, &why] {
      why = stop_reason();
      return !why.empty();
    };
    ev_->placing();
    try {
      if (!f_.input_config.empty()) {
        Configuration c;
        try {
          c = read_configuration(f_.input_config);
          check_configuration_matches(c, p_, f_.input_config);
          run_.emplace(p_, c, stop);
        } catch (const Interrupted&) {
          throw;
        } catch (const Error& e) {
          // Crossed spines in the file, say: a bad start file, refused naming it.
          const std::string m = e.what();
          return refuse(m.rfind("configuration '", 0) == 0
                            ? m
                            : "configuration '" + f_.input_config + "': " + m);
        }
      } else {
        try {
          run_.emplace(p_, stop);
        } catch (const Interrupted&) {
          throw;
        } catch (const Error& e) {
          // A placement or relaxation that cannot succeed: this task cannot run.
          set(SessionStatus::Failed, e.what());
          return false;
        }
      }
    } catch (const Interrupted& e) {
      set(SessionStatus::Interrupted, why + ": stopped during the " + e.what() +
                                          " (nothing saved: the next start redoes it, with the "
                                          "same bits)");
      return false;
    }
    ev_->started(*run_);
    return true;
  }

  // ---- shearing; false: the session ends here ----
  bool shear() {
    auto t_ckpt = Clock::now(), t_prog = t_ckpt;
    const long long stop_at = o_.stop_after_steps >= 0 ? steps0_ + o_.stop_after_steps : -1;
    const long long chunk = std::max(1LL, o_.chunk_steps);
    while (!run_->finished()) {
      long long n = chunk;
      if (stop_at >= 0) n = std::min(n, stop_at - run_->integrator().steps());
      try {
        run_->advance(n);
      } catch (const RunError& e) {
        set(SessionStatus::Failed, std::string("run stopped: ") + e.what());
        return false;
      }
      if (run_->finished()) break;
      std::string why = stop_reason();
      if (why.empty() && stop_at >= 0 && run_->integrator().steps() >= stop_at)
        why = "-stop_after_steps reached";
      if (!why.empty()) {
        checkpoint();
        set(SessionStatus::Interrupted, why + ": checkpoint written to " + f_.checkpoint +
                                            " at step " +
                                            std::to_string(run_->integrator().steps()));
        return false;
      }
      const auto now = Clock::now();
      if (std::chrono::duration<double>(now - t_ckpt).count() >= o_.checkpoint_every) {
        checkpoint();
        t_ckpt = now;
      }
      if (std::chrono::duration<double>(now - t_prog).count() >= o_.progress_every) {
        ev_->progress(*run_, run_->integrator().steps() - steps0_, seconds());
        t_prog = now;
      }
    }
    return true;
  }

  void checkpoint() {
    write_checkpoint(f_.checkpoint, p_, run_->state(), build_, earlier_builds_);
    ev_->checkpointed(*run_);
  }

  // Stops between the final writes when asked: what is written stays, the rest is written from
  // the finished checkpoint by the next start.
  bool stopped_at_the_end(const char* before) {
    const std::string why = stop_reason();
    if (why.empty()) return false;
    set(SessionStatus::Interrupted, why + ": stopped at the end of the task, " + before +
                                        "; the finished state is in " + f_.checkpoint +
                                        " (the next start writes the rest without stepping)");
    return true;
  }

  void finish() {
    checkpoint();
    if (stopped_at_the_end("before writing the result")) return;
    TaskOutput out;
    out.info.steps = run_->integrator().steps();
    out.info.strain = run_->integrator().strain();
    out.info.list_builds = run_->integrator().list_builds();
    out.info.relax = run_->relax_report();
    out.info.wall_seconds = seconds();
    out.info.series_every = o_.series_every;
    out.info.earlier_builds = earlier_builds_;
    out.series = run_->sampler().series();
    out.summary = summarize(out.series, p_.gdot);
    run_->sampler().results(out.measurements);
    out.final_config = run_->integrator().user_configuration();  // the user's labels
    write_task_result(f_.result, p_, build_, out.info, out.series, out.summary, out.measurements);
    if (stopped_at_the_end("after the result, before the final configuration")) return;
    write_configuration(f_.final_config, out.final_config);
    set(SessionStatus::Finished, "");
    r_.output = std::move(out);
  }

  const TaskParams& p_;
  const TaskFiles& f_;
  const SessionOptions& o_;
  const Provenance& build_;
  const StopCheck& stop_;
  SessionEvents quiet_;
  SessionEvents* ev_;

  Clock::time_point t0_;
  std::optional<TaskRun> run_;
  long long steps0_ = 0;
  std::string earlier_builds_;
  SessionResult r_;
};

}  // namespace

TaskSession::TaskSession(TaskParams params, TaskFiles files, SessionOptions options,
                         Provenance build)
    : params_(std::move(params)),
      files_(std::move(files)),
      opt_(std::move(options)),
      build_(std::move(build)) {}

SessionResult TaskSession::run(const StopCheck& stop, SessionEvents* events) {
  return Life(params_, files_, opt_, build_, stop, events).run();
}

}  // namespace sphero
