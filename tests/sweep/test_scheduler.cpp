// Scheduler: longest-expected-first order, speed refinement from reports, end states, counts,
// estimates; and the schedule simulation on the paper's workload within 5 % of the lower bound.
#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "sphero/core/error.hpp"
#include "sphero/sweep/schedule_simulation.hpp"
#include "sphero/sweep/scheduler.hpp"

namespace sphero {
namespace {

using Task = Scheduler::Task;
using State = Scheduler::State;

// A guess of 1 s per particle-step with one particle makes steps read as seconds; the prior then
// weighs kPriorSeconds = 60 particle-steps.
constexpr double kSecond = 1e9;

std::vector<std::size_t> drain(Scheduler& s) {
  std::vector<std::size_t> out;
  while (const std::optional<std::size_t> t = s.next()) out.push_back(*t);
  return out;
}

TEST(Scheduler, HandsOutLongestExpectedFirst) {
  Scheduler s({{0, 1, 100, "a"}, {1, 1, 300, "a"}, {2, 2, 250, "b"}, {3, 1, 200, "b"}}, kSecond);
  // Work is particles * steps: 100, 300, 500, 200.
  EXPECT_EQ(drain(s), (std::vector<std::size_t>{2, 1, 3, 0}));
  EXPECT_FALSE(s.next());
}

TEST(Scheduler, BreaksTiesBySmallestIndex) {
  // Indices need not be dense or sorted; equal expected time across classes too.
  Scheduler s({{40, 1, 100, "a"}, {7, 1, 100, "b"}, {12, 1, 100, "a"}, {3, 1, 50, "a"}}, kSecond);
  EXPECT_EQ(drain(s), (std::vector<std::size_t>{7, 12, 40, 3}));
}

TEST(Scheduler, FirstComeOrderFollowsTheIndex) {
  Scheduler s({{5, 1, 100, "a"}, {2, 1, 10, "b"}, {9, 1, 900, "a"}}, kSecond,
              Scheduler::Order::by_index);
  EXPECT_EQ(drain(s), (std::vector<std::size_t>{2, 5, 9}));
}

TEST(Scheduler, RefinedSpeedsReorderThePendingTasks) {
  const std::vector<Task> tasks = {
      {0, 1, 10000, "a"}, {1, 1, 9000, "b"}, {2, 1, 800, "a"}, {3, 1, 700, "b"}, {4, 1, 750, "c"}};
  {  // Without reports: by work alone.
    Scheduler s(tasks, kSecond);
    EXPECT_EQ(drain(s), (std::vector<std::size_t>{0, 1, 2, 4, 3}));
  }
  Scheduler s(tasks, kSecond);
  ASSERT_EQ(s.next(), 0u);
  ASSERT_EQ(s.next(), 1u);
  s.report(0, 6000, 6000);   // class a at the guess, 1 s per step
  s.report(1, 6000, 12000);  // class b twice as slow
  EXPECT_TRUE(s.measured("a"));
  EXPECT_FALSE(s.measured("c"));
  // The estimator: ratios of totals with the guess (then the global figure) as a one-minute prior.
  const double w0 = Scheduler::kPriorSeconds;  // particle-steps, at 1 s each
  const double global = (18000 + w0 * 1) / (12000 + w0);
  EXPECT_DOUBLE_EQ(s.global_speed_ns() / kSecond, global);
  EXPECT_NEAR(s.speed_ns("a") / kSecond, (6000 + w0 * global) / (6000 + w0), 1e-12);
  EXPECT_NEAR(s.speed_ns("b") / kSecond, (12000 + w0 * global) / (6000 + w0), 1e-12);
  EXPECT_DOUBLE_EQ(s.speed_ns("c"), s.global_speed_ns());  // not measured: the global figure
  EXPECT_EQ(s.steps_left(0), 4000);
  // Task 3 (700 steps of b, ~2 s each) now comes before task 2 (800 of a, ~1 s) and task 4 (750 of
  // c at the global 1.5 s).
  EXPECT_EQ(drain(s), (std::vector<std::size_t>{3, 4, 2}));
}

TEST(Scheduler, AFailedTaskIsNeverHandedOutAgain) {
  Scheduler s({{0, 1, 300, "a"}, {1, 1, 200, "a"}, {2, 1, 100, "a"}}, kSecond);
  ASSERT_EQ(s.next(), 0u);
  s.fail(0, "crossed spines at step 17");
  s.fail(2, "refused: box too small");  // a pending one, refused before it ran
  EXPECT_EQ(s.state(0), State::failed);
  EXPECT_EQ(s.failure(0), "crossed spines at step 17");
  EXPECT_EQ(s.failure(1), "");
  EXPECT_EQ(drain(s), (std::vector<std::size_t>{1}));
  EXPECT_THROW(s.fail(0, "again"), Error);
  EXPECT_THROW(s.finish(0), Error);
  EXPECT_THROW(s.interrupt(2), Error);
  EXPECT_THROW(s.report(2, 1, 1), Error);
  EXPECT_EQ(s.counts().failed, 2u);
}

TEST(Scheduler, AnInterruptedTaskComesBackWithItsStepsLeft) {
  Scheduler s({{0, 1, 1000, "a"}, {1, 1, 700, "a"}, {2, 1, 500, "a"}}, kSecond);
  ASSERT_EQ(s.next(), 0u);
  s.report(0, 400, 400);
  s.interrupt(0);  // as tracked: 600 left
  EXPECT_EQ(s.state(0), State::pending);
  EXPECT_EQ(s.steps_left(0), 600);
  EXPECT_EQ(s.next(), 1u);  // 700 before 600
  EXPECT_EQ(s.next(), 0u);
  EXPECT_EQ(s.steps_left(0), 600);
  // The worker's checkpoint knows better than the reports: it did more after the last one.
  s.interrupt(0, 450);
  EXPECT_EQ(s.steps_left(0), 450);
  EXPECT_EQ(s.next(), 2u);  // 500 before 450
  EXPECT_EQ(s.next(), 0u);
  s.report(0, 450, 450);
  s.finish(0);
  EXPECT_EQ(s.state(0), State::finished);
  EXPECT_FALSE(s.next());
  EXPECT_THROW(s.interrupt(0), Error);
  EXPECT_THROW(s.interrupt(1, -1), Error);
}

TEST(Scheduler, AnInterruptedTaskIsPlacedByItsOwnSpeed) {
  // Task 0 ran at 3 s per step, class a at large at 1 s: its 300 steps left weigh ~900 s.
  Scheduler s({{0, 1, 1000, "a"}, {1, 1, 100000, "a"}, {2, 1, 600, "a"}}, kSecond);
  ASSERT_EQ(s.next(), 1u);
  ASSERT_EQ(s.next(), 0u);
  s.report(1, 90000, 90000);
  s.report(0, 700, 2100);
  s.interrupt(0);
  EXPECT_GT(s.expected_seconds(0), 800);
  EXPECT_NEAR(s.expected_seconds(2), 600, 30);
  EXPECT_EQ(s.next(), 0u);
  EXPECT_EQ(s.next(), 2u);
}

TEST(Scheduler, StopHandsOutNothingButLetsRunningTasksEnd) {
  Scheduler s({{0, 1, 300, "a"}, {1, 1, 200, "a"}, {2, 1, 100, "a"}}, kSecond);
  ASSERT_EQ(s.next(), 0u);
  ASSERT_EQ(s.next(), 1u);
  s.stop();
  EXPECT_TRUE(s.stopped());
  EXPECT_FALSE(s.next());
  EXPECT_FALSE(s.complete());
  s.report(0, 300, 300);
  s.finish(0);
  s.report(1, 50, 50);
  s.interrupt(1);
  EXPECT_FALSE(s.next());
  EXPECT_TRUE(s.complete());
  const Scheduler::Counts c = s.counts();
  EXPECT_EQ(c.pending, 2u);
  EXPECT_EQ(c.finished, 1u);
  EXPECT_EQ(c.running, 0u);
  // Once stopped, only the running tasks count in the estimates.
  EXPECT_EQ(s.time_left(4), 0);
}

TEST(Scheduler, CountsFollowTheStates) {
  Scheduler s({{0, 1, 30, "a"}, {1, 1, 20, "a"}, {2, 1, 10, "b"}, {3, 1, 5, "b"}}, kSecond);
  const auto check = [&](std::size_t p, std::size_t r, std::size_t f, std::size_t x) {
    const Scheduler::Counts c = s.counts();
    EXPECT_EQ(c.pending, p);
    EXPECT_EQ(c.running, r);
    EXPECT_EQ(c.finished, f);
    EXPECT_EQ(c.failed, x);
    EXPECT_EQ(c.total, 4u);
  };
  check(4, 0, 0, 0);
  s.next();
  s.next();
  check(2, 2, 0, 0);
  s.finish(0);
  s.interrupt(1);
  check(3, 0, 1, 0);
  s.fail(3, "no");
  check(2, 0, 1, 1);
  EXPECT_FALSE(s.complete());
  drain(s);
  check(0, 2, 1, 1);
  s.finish(1);
  s.finish(2);
  check(0, 0, 3, 1);
  EXPECT_TRUE(s.complete());
}

TEST(Scheduler, EstimatesTheTimeLeft) {
  Scheduler s({{0, 1, 3, "a"}, {1, 1, 2, "a"}, {2, 1, 2, "a"}}, kSecond);
  // Longest first on 2 workers: 3 on one, 2 + 2 on the other.
  EXPECT_DOUBLE_EQ(s.time_left(2), 4);
  EXPECT_DOUBLE_EQ(s.lower_bound(2), 3.5);
  EXPECT_DOUBLE_EQ(s.time_left(1), 7);
  EXPECT_DOUBLE_EQ(s.lower_bound(3), 3);
  EXPECT_DOUBLE_EQ(s.expected_seconds(0), 3);
  // A running task keeps its worker: 3 left on one, the two pending ones on the other.
  ASSERT_EQ(s.next(), 0u);
  EXPECT_DOUBLE_EQ(s.time_left(2), 4);
  EXPECT_THROW(s.time_left(0), Error);
}

TEST(Scheduler, RefusesBadInput) {
  EXPECT_THROW(Scheduler({{1, 1, 10, "a"}, {1, 1, 20, "a"}}, kSecond), Error);  // index twice
  EXPECT_THROW(Scheduler({{1, 1, -1, "a"}}, kSecond), Error);
  EXPECT_THROW(Scheduler({{1, 1, 10, ""}}, kSecond), Error);
  EXPECT_THROW(Scheduler({{1, 1, 10, "a"}}, 0), Error);
  Scheduler s({{1, 1, 10, "a"}}, kSecond);
  EXPECT_THROW(s.report(1, 1, 1), Error);  // pending, not running
  EXPECT_THROW(s.finish(1), Error);
  EXPECT_THROW(s.state(2), Error);
  EXPECT_THROW(s.speed_ns("b"), Error);
  ASSERT_EQ(s.next(), 1u);
  EXPECT_THROW(s.report(1, -1, 1), Error);
  EXPECT_THROW(s.report(1, 1, -1), Error);
  s.report(1, 15, 15);  // more than expected: 0 left, not negative
  EXPECT_EQ(s.steps_left(1), 0);
}

TEST(Scheduler, AnEmptyListIsCompleteAtOnce) {
  Scheduler s({}, 45);
  EXPECT_FALSE(s.next());
  EXPECT_TRUE(s.complete());
  EXPECT_EQ(s.time_left(8), 0);
}

TEST(ScheduleSimulation, ThePaperWorkloadFollowsTheSpec) {
  const std::vector<SimTask> tasks = paper_workload(WorkloadOptions{});
  std::size_t slowest = 0, big = 0;
  for (const SimTask& t : tasks) {
    EXPECT_GT(t.true_ns, 0);
    if (t.gdot == 1e-7) {
      ++slowest;
      EXPECT_TRUE(t.alpha == 0.01 || t.alpha == 0.001);
      EXPECT_EQ(t.task.steps, 25000000000LL);  // strain 50 / (1e-7 * 0.02)
    }
    if (t.task.particles == 2048) {
      ++big;
      EXPECT_EQ(t.alpha, 4);
      EXPECT_EQ(t.gdot, 4e-7);
    }
    if (t.gdot == 1e-4) {
      EXPECT_EQ(t.task.steps, 75000000LL);  // strain 150
    }
  }
  EXPECT_EQ(slowest, 2u * 17 * 2);
  EXPECT_EQ(big, 17u * 2);
  // Same seed, same workload.
  EXPECT_EQ(paper_workload(WorkloadOptions{})[1234].true_ns, tasks[1234].true_ns);
}

// The paper's sweep, 2006 tasks, fixed seeds: within 5 % of max(total / P, longest) where the
// bound is the total (P = 1, 16), where the two meet (128) and where the longest task is (256).
TEST(ScheduleSimulation, LongestFirstIsWithinFivePercentOfTheBound) {
  const std::vector<SimTask> tasks = paper_workload(WorkloadOptions{});
  ASSERT_EQ(tasks.size(), 2006u);
  for (const std::size_t p : std::vector<std::size_t>{1, 16, 128, 256}) {
    SimOptions o;
    o.workers = p;
    const SimResult r = simulate(tasks, o);
    EXPECT_LE(r.ratio, 1.05) << p << " workers";
    EXPECT_GE(r.ratio, 1.0) << p << " workers";
    EXPECT_GT(r.reports, tasks.size());
  }
  // What the order buys: a random one misses the bound by far where it is tight.
  SimOptions o;
  o.workers = 128;
  o.order = Scheduler::Order::by_index;
  EXPECT_GT(simulate(shuffled_indices(tasks, 7), o).ratio, 1.2);
}

TEST(ScheduleSimulation, JobTimeLimitsInterruptAndResumeEveryTask) {
  WorkloadOptions w;
  w.partial = 0.3;
  const std::vector<SimTask> tasks = paper_workload(w);
  SimOptions o;
  o.workers = 128;
  o.time_limit_s = 7 * 86400;
  const SimResult r = simulate(tasks, o);
  EXPECT_GT(r.jobs, 2u);
  EXPECT_GT(r.interruptions, 100u);
  EXPECT_LE(r.ratio, 1.05);
}

}  // namespace
}  // namespace sphero
