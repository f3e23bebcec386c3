#include "sphero/app/run_program.hpp"

#include <mpi.h>
#include <petscsys.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "sphero/app/petsc_options.hpp"
#include "sphero/app/signals.hpp"
#include "sphero/app/task_options.hpp"
#include "sphero/core/error.hpp"
#include "sphero/core/provenance.hpp"
#include "sphero/io/checkpoint.hpp"
#include "sphero/io/config_text.hpp"
#include "sphero/io/result_file.hpp"
#include "sphero/run/summary.hpp"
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

bool file_exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

std::string format_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char b[64];
  const long long t = (long long)std::llround(s);
  std::snprintf(b, sizeof b, "%lldh%02lldm%02llds", t / 3600, (t / 60) % 60, t % 60);
  return b;
}

int run(const TaskParams& params, const ProgramOptions& o) {
  using clock = std::chrono::steady_clock;
  const Provenance prov = provenance();

  if (!o.force_dump.empty()) {
    Configuration c;
    if (!o.input_config.empty()) {
      c = read_configuration(o.input_config);
    } else {
      TaskRun start(params);
      c = start.integrator().configuration();
    }
    write_force_dump(o.force_dump, c, params.gdot, params.skin);
    std::printf("sphero-run: wrote forces, torques and stress to %s\n", o.force_dump.c_str());
    return kExitOk;
  }

  std::optional<TaskRun> run;
  if (o.restart && (file_exists(o.checkpoint) || file_exists(o.checkpoint + ".prev"))) {
    std::string warning;
    std::optional<Checkpoint> ck = find_checkpoint(o.checkpoint, &warning);
    if (!warning.empty()) std::fprintf(stderr, "sphero-run: warning: %s\n", warning.c_str());
    if (ck) {
      const std::string diff = ck->params.model_difference(params);
      if (!diff.empty())
        throw Error("checkpoint '" + o.checkpoint +
                    "': refusing to continue with other model "
                    "options: " +
                    diff + " (remove the checkpoint to start anew)");
      if (params.total_steps() < ck->state.dyn.step)
        throw Error("checkpoint '" + o.checkpoint + "': -strain " + to_text(params.strain) +
                    " is below the strain already done (" + to_text(ck->state.dyn.strain) + ")");
      run.emplace(params, ck->state);
      std::printf("sphero-run: continuing from %s at step %lld, strain %.6g\n",
                  o.checkpoint.c_str(), ck->state.dyn.step, ck->state.dyn.strain);
    }
  }
  if (!run) {
    if (!o.input_config.empty()) {
      const Configuration c = read_configuration(o.input_config);
      check_configuration_matches(c, params, o.input_config);
      try {
        run.emplace(params, c);
      } catch (const RunError&) {
        throw;
      } catch (const Error& e) {
        // e.g. crossed spines in the file: say which file.
        throw Error("configuration '" + o.input_config + "': " + e.what());
      }
    } else {
      run.emplace(params);
    }
    const RelaxReport& r = run->relax_report();
    std::printf(
        "sphero-run: N = %lld, alpha = %g, phi = %g, gdot = %g, seed = %llu; L = %.6g; "
        "start-up relaxation %lld steps (min r/d %.3g)\n",
        params.N, params.alpha, params.phi, params.gdot, (unsigned long long)params.seed,
        run->integrator().configuration().box.L, r.steps, r.min_r_over_d);
  }
  std::fflush(stdout);

  const auto t_start = clock::now();
  auto t_ckpt = t_start, t_prog = t_start;
  const long long steps0 = run->integrator().steps();
  const long long total = params.total_steps();
  const long long chunk = 200;
  try {
    const long long stop_at = o.stop_after_steps >= 0 ? steps0 + o.stop_after_steps : -1;
    while (!run->finished()) {
      long long n = chunk;
      if (stop_at >= 0) n = std::min(n, stop_at - run->integrator().steps());
      run->advance(n);
      const auto now = clock::now();
      const bool at_stop = stop_at >= 0 && run->integrator().steps() >= stop_at;
      if ((stop_requested() || at_stop) && !run->finished()) {
        write_checkpoint(o.checkpoint, params, run->state(), prov);
        if (at_stop)
          std::printf("sphero-run: -stop_after_steps reached: ");
        else
          std::printf("sphero-run: signal %d: ", stop_signal());
        std::printf("checkpoint written to %s at step %lld; run again to continue\n",
                    o.checkpoint.c_str(), run->integrator().steps());
        return kExitInterrupted;
      }
      if (std::chrono::duration<double>(now - t_ckpt).count() >= o.checkpoint_every) {
        write_checkpoint(o.checkpoint, params, run->state(), prov);
        t_ckpt = now;
      }
      if (std::chrono::duration<double>(now - t_prog).count() >= o.progress_every) {
        const double el = std::chrono::duration<double>(now - t_start).count();
        const long long done = run->integrator().steps();
        const double rate = double(done - steps0) / el;
        std::printf(
            "sphero-run: strain %.4g of %.4g (%.1f%%), step %lld, %.0f steps/s, %.3g "
            "ns/particle-step, left %s\n",
            run->integrator().strain(), params.strain, 100.0 * double(done) / double(total), done,
            rate, 1e9 / (rate * double(params.N)),
            format_duration(double(total - done) / rate).c_str());
        std::fflush(stdout);
        t_prog = now;
      }
    }
  } catch (const RunError& e) {
    std::fprintf(stderr, "sphero-run: run stopped: %s\n", e.what());
    return kExitRunError;
  }

  const double wall = std::chrono::duration<double>(clock::now() - t_start).count();
  // The finished state is saved first: if the result cannot be written (full disk), running the
  // same command again writes it from this checkpoint without stepping.
  const RunState st = run->state();
  write_checkpoint(o.checkpoint, params, st, prov);
  RunInfo info;
  info.steps = run->integrator().steps();
  info.strain = run->integrator().strain();
  info.list_builds = run->integrator().list_builds();
  info.relax = run->relax_report();
  info.wall_seconds = wall;
  info.series_every = o.series_every;
  const Summary summary = summarize(run->sampler().series(), params.gdot);
  ArrayMap measurements;
  run->sampler().results(measurements);
  write_task_result(o.output, params, prov, info, run->sampler().series(), summary, measurements);
  write_configuration(o.final_config, run->integrator().configuration());
  const auto& p = summary.at("p");
  const auto& s = summary.at("sigma");
  std::printf(
      "sphero-run: done: %lld steps, strain %.6g, %lld samples, %lld list builds, "
      "%.1f s; p = %.6g +- %.2g, sigma = %.6g +- %.2g%s\n",
      info.steps, info.strain, (long long)run->sampler().series().rows(), info.list_builds, wall,
      p.value, p.error, s.value, s.error,
      (p.converged && s.converged) ? "" : " (errors not converged: run longer)");
  std::printf("sphero-run: result %s, final configuration %s\n", o.output.c_str(),
              o.final_config.c_str());
  return kExitOk;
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
      if (size != 1) throw Error("sphero-run runs one task on one rank; use the sweep driver");
      install_stop_signal_handlers();
      return run(params, o);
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
