#include "sphero/app/run_program.hpp"

#include <mpi.h>
#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sphero/app/petsc_options.hpp"
#include "sphero/app/signals.hpp"
#include "sphero/app/task_options.hpp"
#include "sphero/app/task_session.hpp"
#include "sphero/core/error.hpp"
#include "sphero/core/wall_clock.hpp"
#include "sphero/io/config_text.hpp"
#include "sphero/run/force_snapshot.hpp"
#include "sphero/run/task_run.hpp"

namespace sphero {
namespace {

const char* kHelp =
    "sphero-run: one sheared spherocylinder task (alpha, phi, gdot, seed).\n"
    "Writes an HDF5 result, the final configuration as text, and checkpoints; run again with\n"
    "the same options to continue an interrupted run.\n";

struct ProgramOptions {
  std::string output = "sphero_result.h5";
  std::string checkpoint;         // default: <output>.chk
  std::string input_config;       // start from this text configuration
  std::string final_config;       // default: <output>.final.txt
  std::string force_dump;         // write forces of -input_config (or the start) and stop
  double checkpoint_every = 900;  // wall-clock seconds
  double progress_every = 30;     // wall-clock seconds
  PetscInt series_every = 1;
  PetscBool restart = PETSC_TRUE;
  PetscInt stop_after_steps = -1;  // stop (checkpoint, exit 75) after this many steps of this call
  PetscBool accept_other_build = PETSC_FALSE;
};

PetscErrorCode declare(ProgramOptions* o) {
  char out[PETSC_MAX_PATH_LEN], chk[PETSC_MAX_PATH_LEN], in[PETSC_MAX_PATH_LEN],
      fin[PETSC_MAX_PATH_LEN], dump[PETSC_MAX_PATH_LEN];
  std::snprintf(out, sizeof out, "%s", o->output.c_str());
  chk[0] = in[0] = fin[0] = dump[0] = '\0';
  PetscFunctionBeginUser;
  PetscOptionsBegin(PETSC_COMM_WORLD, nullptr, "Input and output of sphero-run", "sphero");
  PetscCall(PetscOptionsString("-output", "HDF5 result file", "", out, out, sizeof out, nullptr));
  PetscCall(PetscOptionsString("-checkpoint", "Checkpoint file (default <output>.chk)", "", chk,
                               chk, sizeof chk, nullptr));
  PetscCall(PetscOptionsString("-input_config",
                               "Start from this text configuration (x y theta R A per line)", "",
                               in, in, sizeof in, nullptr));
  PetscCall(PetscOptionsString("-final_config",
                               "Write the final configuration here (default <output>.final.txt)",
                               "", fin, fin, sizeof fin, nullptr));
  PetscCall(PetscOptionsString("-force_dump",
                               "Write every particle's force and torque and the stress of the "
                               "starting configuration to this file, then stop",
                               "", dump, dump, sizeof dump, nullptr));
  PetscCall(PetscOptionsReal("-checkpoint_every", "Wall-clock seconds between checkpoints", "",
                             o->checkpoint_every, &o->checkpoint_every, nullptr));
  PetscCall(PetscOptionsReal("-progress_every", "Wall-clock seconds between progress lines", "",
                             o->progress_every, &o->progress_every, nullptr));
  PetscCall(PetscOptionsInt("-series_every", "Store every k-th sample in the result's time series",
                            "", o->series_every, &o->series_every, nullptr));
  PetscCall(PetscOptionsBool("-restart", "Continue from the checkpoint if there is one", "",
                             o->restart, &o->restart, nullptr));
  PetscCall(PetscOptionsInt("-stop_after_steps",
                            "Write a checkpoint and stop (exit 75) after this many steps of this "
                            "invocation, as on SIGTERM (-1: run to the end)",
                            "", o->stop_after_steps, &o->stop_after_steps, nullptr));
  PetscCall(PetscOptionsBool("-accept_other_build",
                             "Continue a checkpoint written by another build (other code version, "
                             "compiler, flags or instruction set); the result records it",
                             "", o->accept_other_build, &o->accept_other_build, nullptr));
  PetscOptionsEnd();
  o->output = out;
  o->checkpoint = chk[0] ? chk : o->output + ".chk";
  o->input_config = in;
  o->final_config = fin[0] ? fin : o->output + ".final.txt";
  o->force_dump = dump;
  PetscFunctionReturn(0);
}

ProgramOptions read_program_options() {
  require_numbers({"-checkpoint_every", "-progress_every"}, {"-series_every", "-stop_after_steps"});
  ProgramOptions o;
  petsc_check(declare(&o), "program options");
  if (!(o.checkpoint_every > 0))
    throw Error("option -checkpoint_every " + to_text(o.checkpoint_every) +
                " is out of range: allowed > 0 seconds");
  if (!(o.progress_every > 0))
    throw Error("option -progress_every " + to_text(o.progress_every) +
                " is out of range: allowed > 0 seconds");
  if (o.series_every < 1)
    throw Error("option -series_every " + std::to_string(o.series_every) +
                " is out of range: allowed >= 1");
  if (o.stop_after_steps < -1)
    throw Error("option -stop_after_steps " + std::to_string(o.stop_after_steps) +
                " is out of range: allowed -1 (off) or >= 0");
  if (o.output.empty()) throw Error("option -output is empty: a file name is needed");
  return o;
}

// What sphero-run shows of a task's life.
class Console : public SessionEvents {
 public:
  explicit Console(const TaskParams& p) : p_(p) {}
  void warning(const std::string& text) override {
    std::fprintf(stderr, "sphero-run: warning: %s\n", text.c_str());
  }
  void resumed(const std::string& checkpoint, long long step, double strain) override {
    std::printf("sphero-run: continuing from %s at step %lld, strain %.6g\n", checkpoint.c_str(),
                step, strain);
    std::fflush(stdout);
  }
  void placing() override {
    std::printf("sphero-run: placing %lld particles and relaxing them\n", p_.N);
    std::fflush(stdout);
  }
  void started(const TaskRun& run) override {
    const RelaxReport& r = run.relax_report();
    std::printf(
        "sphero-run: N = %lld, alpha = %g, phi = %g, gdot = %g, seed = %llu; L = %.6g; "
        "start-up relaxation %lld steps (min r/d %.3g)\n",
        p_.N, p_.alpha, p_.phi, p_.gdot, (unsigned long long)p_.seed,
        run.integrator().configuration().box.L, r.steps, r.min_r_over_d);
    std::fflush(stdout);
  }
  void progress(const TaskRun& run, long long steps_run, double seconds) override {
    const long long done = run.integrator().steps(), total = p_.total_steps();
    const double rate = double(steps_run) / seconds;
    std::printf(
        "sphero-run: strain %.4g of %.4g (%.1f%%), step %lld, %.0f steps/s, %.3g "
        "ns/particle-step, left %s\n",
        run.integrator().strain(), p_.strain, 100.0 * double(done) / double(total), done, rate,
        1e9 / (rate * double(p_.N)), format_duration(double(total - done) / rate).c_str());
    std::fflush(stdout);
  }

 private:
  const TaskParams& p_;
};

int exit_code(SessionStatus s) {
  switch (s) {
    case SessionStatus::Finished:
      return kExitOk;
    case SessionStatus::Interrupted:
      return kExitInterrupted;
    case SessionStatus::Failed:
      return kExitRunError;
    case SessionStatus::Refused:
      return kExitBadInput;
    case SessionStatus::IoFailure:
      return kExitIoError;
  }
  return kExitBadInput;
}

int force_dump(const TaskParams& params, const ProgramOptions& o) {
  Configuration c;
  if (!o.input_config.empty()) {
    c = read_configuration(o.input_config);
  } else {
    TaskRun start(params);
    c = start.integrator().user_configuration();  // the dump names particles by label
  }
  ForceSnapshot snap;
  try {
    snap = force_snapshot(c, params.gdot, params.skin);
  } catch (const Error& e) {
    throw Error("force dump '" + o.force_dump + "': " + e.what());
  }
  write_force_dump(o.force_dump, c, snap.forces, snap.stress, params.gdot, params.skin);
  std::printf("sphero-run: wrote forces, torques and stress to %s\n", o.force_dump.c_str());
  return kExitOk;
}

// Which errors are not trusted (summary.hpp: converged) and the run length that would do: the
// largest strain_needed among them, plus the transient (the -strain to ask for).
std::string convergence_line(const Summary& summary, double transient) {
  std::vector<std::string> open;
  double needed = 0;
  std::size_t total = 0;
  for (const auto& [k, e] : summary) {
    if (!std::isfinite(e.value)) continue;  // undefined (no samples): nothing to trust
    ++total;
    if (e.converged) continue;
    open.push_back(k.rfind("mean/", 0) == 0 ? k.substr(5) : k);
    if (std::isfinite(e.strain_needed)) needed = std::max(needed, e.strain_needed);
  }
  if (open.empty())
    return "sphero-run: errors converged for all " + std::to_string(total) + " quantities\n";
  std::string names;
  for (std::size_t k = 0; k < open.size() && k < 8; ++k) names += (k ? ", " : "") + open[k];
  if (open.size() > 8) names += ", ...";
  char buf[128];
  std::snprintf(buf, sizeof buf, "they need a sampled strain of %.4g: run with -strain %.4g",
                needed, needed + transient);
  return "sphero-run: errors not converged for " + std::to_string(open.size()) + " of " +
         std::to_string(total) + " quantities (" + names + "); " + buf + "\n";
}

int run(const TaskParams& params, const ProgramOptions& o) {
  if (!o.force_dump.empty()) return force_dump(params, o);

  TaskFiles files{o.output, o.checkpoint, o.final_config, o.input_config};
  SessionOptions so;
  so.checkpoint_every = o.checkpoint_every;
  so.progress_every = o.progress_every;
  so.series_every = o.series_every;
  so.stop_after_steps = o.stop_after_steps;
  so.restart = o.restart == PETSC_TRUE;
  so.accept_other_build = o.accept_other_build == PETSC_TRUE;
  Console console(params);
  const StopCheck stop = [] {
    return stop_requested() ? "signal " + std::to_string(stop_signal()) : std::string();
  };
  const SessionResult r = TaskSession(params, files, so).run(stop, &console);
  switch (r.status) {
    case SessionStatus::Finished: {
      const TaskOutput& out = *r.output;
      std::printf(
          "sphero-run: done: %lld steps, strain %.6g, %lld samples, %lld list builds, %.1f s",
          out.info.steps, out.info.strain, (long long)out.series.rows(), out.info.list_builds,
          r.wall_seconds);
      for (const char* q : {"p", "sigma"}) {
        const auto it = out.summary.find(q);
        if (it == out.summary.end()) continue;
        std::printf("; %s = %.6g +- %.2g", q, it->second.value, it->second.error);
      }
      std::printf("\n%s", convergence_line(out.summary, params.transient).c_str());
      std::printf("sphero-run: result %s, final configuration %s\n", o.output.c_str(),
                  o.final_config.c_str());
      break;
    }
    case SessionStatus::Interrupted:
      std::printf("sphero-run: %s; run again to continue\n", r.message.c_str());
      break;
    case SessionStatus::IoFailure:
      std::fprintf(stderr,
                   "sphero-run: cannot write: %s (the last checkpoint stays; free space or fix "
                   "the path and run again to continue)\n",
                   r.message.c_str());
      break;
    case SessionStatus::Failed:
    case SessionStatus::Refused:
      std::fprintf(stderr, "sphero-run: %s\n", r.message.c_str());
      break;
  }
  return exit_code(r.status);
}

}  // namespace

int run_program(int argc, char** argv) {
  try {
    PetscSession petsc(&argc, &argv, kHelp);
    int size = 1;
    MPI_Comm_size(PETSC_COMM_WORLD, &size);
    try {
      const TaskParams params = read_task_options();
      const ProgramOptions o = read_program_options();
      if (help_requested()) return kExitOk;
      refuse_unused_options();
      if (size != 1)
        throw Error(
            "sphero-run runs one task on one rank; for many tasks on many ranks use sphero-sweep");
      return run(params, o);
    } catch (const IoError& e) {
      std::fprintf(stderr, "sphero-run: %s\n", e.what());
      return kExitIoError;
    } catch (const Error& e) {
      std::fprintf(stderr, "sphero-run: %s\n", e.what());
      return kExitBadInput;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sphero-run: %s\n", e.what());
    return kExitBadInput;
  }
}

}  // namespace sphero
