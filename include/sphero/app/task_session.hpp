#pragma once
// One task's life: start (from the seed or a start file) or resume (from its checkpoint), advance
// in chunks, checkpoint, finish, write its files. sphero-run and every sphero-sweep worker run a
// task through this one piece, so a task gives the same bits whoever runs it.
//
// The session prints nothing and exits nothing: what a program shows comes through
// SessionEvents, and the end is a typed outcome (SessionStatus) with a message.
//
// Order of the end of a task: the finished state is checkpointed first, then the result, then the
// final configuration; a stop request between two of these writes stops there (Interrupted), and
// the next start finds the finished checkpoint and writes the rest without stepping.
#include <functional>
#include <optional>
#include <string>

#include "sphero/core/array_map.hpp"
#include "sphero/core/provenance.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/measure/sampler.hpp"
#include "sphero/run/task_output.hpp"
#include "sphero/run/task_params.hpp"
#include "sphero/run/task_run.hpp"

namespace sphero {

struct TaskFiles {
  std::string result;        // HDF5 result
  std::string checkpoint;    // checkpoint (the one it replaces is kept as <checkpoint>.prev)
  std::string final_config;  // final configuration, text
  std::string input_config;  // start from this configuration; empty: from the seed
  // <result>, <result>.chk, <result>.final.txt, no start file.
  static TaskFiles next_to(const std::string& result);
};

struct SessionOptions {
  double checkpoint_every = 900;    // wall-clock seconds between checkpoints
  double progress_every = 30;       // wall-clock seconds between progress events
  long long chunk_steps = 200;      // steps between looks at the clocks and the stop request
  long long series_every = 1;       // store every k-th sample in the result's series
  long long stop_after_steps = -1;  // checkpoint and stop after this many steps (-1: off)
  bool restart = true;              // continue from the checkpoint when there is one
  bool accept_other_build = false;  // continue a checkpoint that another build wrote
};

enum class SessionStatus {
  Finished,     // checkpoint, result and final configuration written
  Interrupted,  // stopped on request; the checkpoint holds every step done (if any was done)
  Failed,       // the task cannot go on: crossed spines, a non-finite value, a placement or
                // relaxation that cannot succeed; the last checkpoint stays
  Refused,      // bad input found before any work: a checkpoint of another model or build, a
                // damaged checkpoint, a bad start file, an output folder that cannot be written
  IoFailure,    // a write failed after work was done (full disk, quota, file-size limit); the
                // last good checkpoint stays
};
const char* to_string(SessionStatus s);

struct SessionResult {
  SessionStatus status = SessionStatus::Refused;
  std::string message;               // what went wrong, or for Interrupted what was saved where
  long long steps = 0;               // steps of the task done when the session ended
  long long steps_run = 0;           // steps done by this session
  double wall_seconds = 0;           // of this session
  bool resumed = false;              // continued from a checkpoint
  std::optional<TaskOutput> output;  // Finished only
};

// What a program may want to show; every default ignores the event.
class SessionEvents {
 public:
  virtual ~SessionEvents() = default;
  virtual void warning(const std::string& /*text*/) {}
  virtual void resumed(const std::string& /*checkpoint*/, long long /*step*/, double /*strain*/) {}
  // A fresh start begins: the placement (or reading the start file) and the start-up relaxation
  // come next.
  virtual void placing() {}
  // After the placement (or the start file) and the start-up relaxation.
  virtual void started(const TaskRun& /*run*/) {}
  // Every SessionOptions::progress_every seconds: the run, steps done by this session, seconds.
  virtual void progress(const TaskRun& /*run*/, long long /*steps_run*/, double /*seconds*/) {}
  virtual void checkpointed(const TaskRun& /*run*/) {}
};

// Asked between chunks of steps, during the start-up relaxation and between the final writes: a
// non-empty text (e.g. "signal 15") stops the session; the text starts its message.
using StopCheck = std::function<std::string()>;

class TaskSession {
 public:
  TaskSession(TaskParams params, TaskFiles files, SessionOptions options,
              Provenance build = provenance());
  SessionResult run(const StopCheck& stop = {}, SessionEvents* events = nullptr);

  const TaskParams& params() const { return params_; }
  const TaskFiles& files() const { return files_; }

 private:
  TaskParams params_;
  TaskFiles files_;
  SessionOptions opt_;
  Provenance build_;
};

}  // namespace sphero
