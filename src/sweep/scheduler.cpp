#include "sphero/sweep/scheduler.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <queue>
#include <tuple>

#include "sphero/core/error.hpp"

namespace sphero {

namespace {

const char* state_name(Scheduler::State s) {
  switch (s) {
    case Scheduler::State::pending:
      return "pending";
    case Scheduler::State::running:
      return "running";
    case Scheduler::State::finished:
      return "finished";
    case Scheduler::State::failed:
      return "failed";
  }
  return "?";
}

}  // namespace

Scheduler::Scheduler(std::vector<Task> tasks, double guess_ns, Order order)
    : guess_ns_(guess_ns), order_(order) {
  if (!(guess_ns > 0) || !std::isfinite(guess_ns))
    throw Error("scheduler: the speed guess must be a finite number of ns > 0, got " +
                to_text(guess_ns));
  prior_work_ = kPriorSeconds / (guess_ns * 1e-9);
  std::map<std::string, std::size_t> class_of;
  slots_.reserve(tasks.size());
  for (Task& t : tasks) {
    if (t.particles < 0 || t.steps < 0)
      throw Error("scheduler: task " + std::to_string(t.index) + " has " +
                  std::to_string(t.particles) + " particles and " + std::to_string(t.steps) +
                  " steps left; both must be >= 0");
    if (t.speed_class.empty())
      throw Error("scheduler: task " + std::to_string(t.index) + " has no speed class");
    if (!where_.emplace(t.index, slots_.size()).second)
      throw Error("scheduler: task index " + std::to_string(t.index) + " given twice");
    const auto [it, added] = class_of.emplace(t.speed_class, classes_.size());
    if (added) classes_.push_back(Class{t.speed_class, 0, 0, {}});
    Slot s;
    s.task = std::move(t);
    s.cls = it->second;
    slots_.push_back(std::move(s));
  }
  counts_.total = slots_.size();
  for (Slot& s : slots_) to_pending(s);
}

Scheduler::Slot& Scheduler::slot(std::size_t task, const char* what) {
  const auto it = where_.find(task);
  if (it == where_.end())
    throw Error(std::string("scheduler: ") + what + " of task " + std::to_string(task) +
                ", which it does not have");
  return slots_[it->second];
}

const Scheduler::Slot& Scheduler::slot(std::size_t task) const {
  const auto it = where_.find(task);
  if (it == where_.end()) throw Error("scheduler: no task " + std::to_string(task));
  return slots_[it->second];
}

double Scheduler::work(const Slot& s) const {
  return static_cast<double>(s.task.particles) * static_cast<double>(s.task.steps);
}

std::pair<double, std::size_t> Scheduler::key(const Slot& s) const {
  return {order_ == Order::longest_first ? -work(s) : 0.0, s.task.index};
}

void Scheduler::to_pending(Slot& s) {
  s.state = State::pending;
  if (s.measured())
    pending_measured_.insert(s.task.index);
  else
    classes_[s.cls].pending.insert(key(s));
  ++counts_.pending;
}

double Scheduler::global_speed_ns() const {
  return 1e9 * (seconds_ + prior_work_ * guess_ns_ * 1e-9) / (work_ + prior_work_);
}

double Scheduler::class_speed(const Class& c, double global) const {
  return 1e9 * (c.seconds + prior_work_ * global * 1e-9) / (c.work + prior_work_);
}

double Scheduler::task_speed(const Slot& s, double class_ns) const {
  if (!s.measured()) return class_ns;  // the same bits as the order of the class's tasks
  return 1e9 * (s.reported_seconds + prior_work_ * class_ns * 1e-9) /
         (s.reported_work + prior_work_);
}

std::optional<std::size_t> Scheduler::next() {
  if (stopped_ || counts_.pending == 0) return std::nullopt;
  const double global = global_speed_ns();
  const bool longest = order_ == Order::longest_first;
  bool found = false;
  double best_time = 0;
  std::size_t best_index = 0;
  const auto consider = [&](double time, std::size_t index) {
    if (!found || time > best_time || (time == best_time && index < best_index)) {
      found = true;
      best_time = time;
      best_index = index;
    }
  };
  for (const Class& c : classes_) {
    if (c.pending.empty()) continue;
    const auto& [neg_work, index] = *c.pending.begin();
    consider(longest ? -neg_work * class_speed(c, global) : 0, index);
  }
  for (std::size_t index : pending_measured_) {
    const Slot& s = slots_[where_.at(index)];
    consider(longest ? work(s) * task_speed(s, class_speed(classes_[s.cls], global)) : 0, index);
  }
  Slot& s = slots_[where_.at(best_index)];
  if (s.measured())
    pending_measured_.erase(best_index);
  else
    classes_[s.cls].pending.erase(key(s));
  s.state = State::running;
  --counts_.pending;
  ++counts_.running;
  return best_index;
}

void Scheduler::report(std::size_t task, long long steps, double seconds) {
  Slot& s = slot(task, "a report");
  if (s.state != State::running)
    throw Error("scheduler: a report of task " + std::to_string(task) + ", which is " +
                state_name(s.state) + ", not running");
  if (steps < 0 || !(seconds >= 0) || !std::isfinite(seconds))
    throw Error("scheduler: task " + std::to_string(task) + " reports " + std::to_string(steps) +
                " steps in " + to_text(seconds) + " s; both must be finite and >= 0");
  const double w = static_cast<double>(s.task.particles) * static_cast<double>(steps);
  Class& c = classes_[s.cls];
  c.work += w;
  c.seconds += seconds;
  s.reported_work += w;
  s.reported_seconds += seconds;
  work_ += w;
  seconds_ += seconds;
  // The steps left are an estimate: a worker that overshoots them leaves 0, not a negative.
  s.task.steps = std::max(0LL, s.task.steps - steps);
}

void Scheduler::finish(std::size_t task) {
  Slot& s = slot(task, "the end");
  if (s.state != State::running)
    throw Error("scheduler: task " + std::to_string(task) + " finished, but it is " +
                state_name(s.state) + ", not running");
  s.state = State::finished;
  s.task.steps = 0;
  --counts_.running;
  ++counts_.finished;
}

void Scheduler::fail(std::size_t task, const std::string& message) {
  Slot& s = slot(task, "a failure");
  if (s.state == State::running) {
    --counts_.running;
  } else if (s.state == State::pending) {
    if (s.measured())
      pending_measured_.erase(task);
    else
      classes_[s.cls].pending.erase(key(s));
    --counts_.pending;
  } else {
    throw Error("scheduler: task " + std::to_string(task) + " failed, but it is already " +
                state_name(s.state));
  }
  s.state = State::failed;
  s.failure = message;
  ++counts_.failed;
}

void Scheduler::interrupt(std::size_t task) {
  Slot& s = slot(task, "an interruption");
  interrupt(task, s.task.steps);
}

void Scheduler::interrupt(std::size_t task, long long steps_left) {
  Slot& s = slot(task, "an interruption");
  if (s.state != State::running)
    throw Error("scheduler: task " + std::to_string(task) + " interrupted, but it is " +
                state_name(s.state) + ", not running");
  if (steps_left < 0)
    throw Error("scheduler: task " + std::to_string(task) + " interrupted with " +
                std::to_string(steps_left) + " steps left; must be >= 0");
  s.task.steps = steps_left;
  --counts_.running;
  to_pending(s);
}

Scheduler::State Scheduler::state(std::size_t task) const {
  return slot(task).state;
}

long long Scheduler::steps_left(std::size_t task) const {
  return slot(task).task.steps;
}

double Scheduler::expected_seconds(std::size_t task) const {
  const Slot& s = slot(task);
  return work(s) * task_speed(s, class_speed(classes_[s.cls], global_speed_ns())) * 1e-9;
}

const std::string& Scheduler::failure(std::size_t task) const {
  return slot(task).failure;
}

double Scheduler::speed_ns(const std::string& speed_class) const {
  for (const Class& c : classes_)
    if (c.name == speed_class) return class_speed(c, global_speed_ns());
  throw Error("scheduler: no task has speed class '" + speed_class + "'");
}

bool Scheduler::measured(const std::string& speed_class) const {
  for (const Class& c : classes_)
    if (c.name == speed_class) return c.work > 0 || c.seconds > 0;
  throw Error("scheduler: no task has speed class '" + speed_class + "'");
}

void Scheduler::remaining_seconds(std::vector<double>& running,
                                  std::vector<double>& pending) const {
  const double global = global_speed_ns();
  std::vector<double> speed(classes_.size());
  for (std::size_t c = 0; c < classes_.size(); ++c) speed[c] = class_speed(classes_[c], global);
  running.clear();
  pending.clear();
  // (-seconds or 0, index, seconds): sorted, next()'s order.
  std::vector<std::tuple<double, std::size_t, double>> order;
  for (const Slot& s : slots_) {
    const double sec = work(s) * task_speed(s, speed[s.cls]) * 1e-9;
    if (s.state == State::running) running.push_back(sec);
    if (s.state == State::pending && !stopped_)
      order.emplace_back(order_ == Order::longest_first ? -sec : 0.0, s.task.index, sec);
  }
  std::sort(order.begin(), order.end());
  for (const auto& o : order) pending.push_back(std::get<2>(o));
}

double Scheduler::time_left(std::size_t workers) const {
  if (workers == 0) throw Error("scheduler: time_left wants at least one worker");
  std::vector<double> running, pending;
  remaining_seconds(running, pending);
  // The running tasks first, longest first, so each has a worker of its own when there are
  // enough; then the pending ones on the earliest free worker.
  std::sort(running.begin(), running.end(), std::greater<>());
  std::priority_queue<double, std::vector<double>, std::greater<>> free_at;
  for (std::size_t w = 0; w < workers; ++w) free_at.push(0.0);
  double end = 0;
  const auto place = [&](double sec) {
    const double t = free_at.top() + sec;
    free_at.pop();
    free_at.push(t);
    end = std::max(end, t);
  };
  for (double sec : running) place(sec);
  for (double sec : pending) place(sec);
  return end;
}

double Scheduler::lower_bound(std::size_t workers) const {
  if (workers == 0) throw Error("scheduler: lower_bound wants at least one worker");
  std::vector<double> running, pending;
  remaining_seconds(running, pending);
  double total = 0, longest = 0;
  for (const auto* v : {&running, &pending})
    for (double sec : *v) {
      total += sec;
      longest = std::max(longest, sec);
    }
  return std::max(total / static_cast<double>(workers), longest);
}

}  // namespace sphero
