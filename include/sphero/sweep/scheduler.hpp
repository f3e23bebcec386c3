#pragma once
// The sweep's scheduling policy as a plain state machine (no MPI, no clock): rank 0 of the sweep
// driver asks it which task to hand out next and tells it what the workers report. Tasks differ in
// cost by four orders of magnitude, so it is dynamic longest-expected-first: next() hands out the
// pending task with the largest expected remaining time, (particles * steps left) * its speed
// (its class's until it ran, see below), ties to the smallest index.
//
// Speed estimator (ns per particle-step), ratios of totals, so each report counts by its work:
//   global  = (sum seconds + w0 * guess) / (sum particle-steps + w0)          all reports
//   class c = (sum_c seconds + w0 * global) / (sum_c particle-steps + w0)     reports of c's tasks
//   task t  = (sum_t seconds + w0 * class) / (sum_t particle-steps + w0)      reports of t
// w0 is the work the guess does in kPriorSeconds: each prior counts as one minute measured, so a
// first short report (start-up dominated) cannot swing the order, a class not yet measured gets
// the global figure and a task not yet run its class's. A task's own figure matters for the time
// it has left once it ran (a dense packing is slower than its class), for progress lines and
// for its place when it comes back interrupted. Reported seconds include whatever a step costs
// around it (sampling, checkpoints), which is what the order needs.
//
// Cost: next() compares the head of each class (tasks of a class keep their order whatever its
// speed) and the pending tasks that ran before: O(classes + those + log n).
#include <cstddef>
#include <optional>
#include <set>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace sphero {

class Scheduler {
 public:
  struct Task {
    std::size_t index = 0;    // the caller's name for it (its row in the task table); unique
    long long particles = 0;  // N
    long long steps = 0;      // steps left (all of them, or what a checkpoint has not done)
    std::string speed_class;  // tasks of one class share a speed (the driver: to_text(alpha))
  };
  enum class State { pending, running, finished, failed };
  // by_index is first-come (smallest index first), for comparisons and debugging.
  enum class Order { longest_first, by_index };
  struct Counts {
    std::size_t pending = 0, running = 0, finished = 0, failed = 0, total = 0;
  };

  static constexpr double kPriorSeconds = 60;

  // Refuses duplicate indices, negative work, an empty class name and a guess that is not > 0.
  Scheduler(std::vector<Task> tasks, double guess_ns, Order order = Order::longest_first);

  // The task to start now (marked running), or nothing: none pending, or stop() was called.
  std::optional<std::size_t> next();

  // Progress of a running task: steps done since its last report, in wall seconds. Lowers its
  // steps left (not below 0) and refines the speeds.
  void report(std::size_t task, long long steps, double seconds);
  // End states of a running task. fail() also takes a pending one (refused before it ran); a
  // failed task is never handed out again. interrupt() puts it back to pending with its steps
  // left, as tracked from the reports or as the worker's checkpoint says.
  void finish(std::size_t task);
  void fail(std::size_t task, const std::string& message);
  void interrupt(std::size_t task);
  void interrupt(std::size_t task, long long steps_left);
  // From now on next() hands out nothing; running tasks still report and end.
  void stop() { stopped_ = true; }

  bool stopped() const { return stopped_; }
  // Nothing running and nothing more to hand out: the driver can shut the workers down.
  bool complete() const { return counts_.running == 0 && (stopped_ || counts_.pending == 0); }
  const Counts& counts() const { return counts_; }
  Order order() const { return order_; }

  State state(std::size_t task) const;
  long long steps_left(std::size_t task) const;
  double expected_seconds(std::size_t task) const;        // steps left at its own speed
  const std::string& failure(std::size_t task) const;     // the message of a failed task; else ""
  double speed_ns(const std::string& speed_class) const;  // refuses a class no task has
  double global_speed_ns() const;
  bool measured(const std::string& speed_class) const;  // has any report counted for it

  // Expected time to finish what is left (running tasks, and pending ones unless stopped) on
  // `workers` workers, each running task on its own worker from its last report on and the
  // pending ones placed in next()'s order on the first free worker: what this policy does if
  // the estimates hold. For progress lines.
  double time_left(std::size_t workers) const;
  // max(total expected left / workers, longest expected left): no schedule can beat it.
  double lower_bound(std::size_t workers) const;

 private:
  struct Slot {
    Task task;
    std::size_t cls = 0;
    State state = State::pending;
    double reported_seconds = 0, reported_work = 0;
    std::string failure;
    bool measured() const { return reported_work > 0 || reported_seconds > 0; }
  };
  struct Class {
    std::string name;
    double seconds = 0, work = 0;  // reported totals
    // Its pending tasks that never ran, first in next()'s order: (-work or 0, index). They share
    // one speed, so no change of speed reorders them.
    std::set<std::pair<double, std::size_t>> pending;
  };

  Slot& slot(std::size_t task, const char* what);
  const Slot& slot(std::size_t task) const;
  std::pair<double, std::size_t> key(const Slot& s) const;
  void to_pending(Slot& s);
  double class_speed(const Class& c, double global) const;
  double task_speed(const Slot& s, double class_ns) const;
  double work(const Slot& s) const;  // particle-steps left
  // Expected seconds left of the running tasks, and of the pending ones in next()'s order
  // (none once stopped).
  void remaining_seconds(std::vector<double>& running, std::vector<double>& pending) const;

  std::vector<Slot> slots_;
  std::unordered_map<std::size_t, std::size_t> where_;  // task index -> slot
  std::vector<Class> classes_;
  std::set<std::size_t> pending_measured_;  // pending tasks that ran before (interrupted), by index
  double guess_ns_;
  double prior_work_;  // w0
  double seconds_ = 0, work_ = 0;
  Order order_;
  bool stopped_ = false;
  Counts counts_;
};

}  // namespace sphero
