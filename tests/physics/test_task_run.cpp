// One task (SPEC sections 1 and 3): option validation (each bad value refused, naming the option,
// its value and the range), the box-size rule with the smallest N that works, the step arithmetic
// of the schedule, and a short TaskRun: its sample count, bit-for-bit reproducibility, and an
// in-process save/restore through TaskRun::state() that continues bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "same_bits.hpp"
#include "sphero/core/error.hpp"
#include "sphero/run/task_run.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

using test::same_bits;
bool same_bits(const ArrayMap& a, const ArrayMap& b) {
  if (a.size() != b.size()) return false;
  for (const auto& [k, v] : a) {
    const auto it = b.find(k);
    if (it == b.end() || !same_bits(v, it->second)) return false;
  }
  return true;
}
bool same_bits(const RunState& a, const RunState& b) {
  const Configuration &p = a.dyn.config, &q = b.dyn.config;
  return same_bits(p.x, q.x) && same_bits(p.y, q.y) && same_bits(p.ux, q.ux) &&
         same_bits(p.uy, q.uy) && same_bits(p.theta, q.theta) && p.box.gamma == q.box.gamma &&
         p.box.L == q.box.L && a.dyn.strain == b.dyn.strain && a.dyn.step == b.dyn.step &&
         same_bits(a.dyn.dnx, b.dyn.dnx) && same_bits(a.dyn.dny, b.dyn.dny) &&
         same_bits(a.dyn.list_ref.x, b.dyn.list_ref.x) &&
         a.dyn.list_ref.builds == b.dyn.list_ref.builds &&
         same_bits(a.measurements, b.measurements);
}

// The message of the sphero::Error that f throws ("" when it does not throw).
std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

std::string str(double v) {
  return to_text(v);
}

struct BadValue {
  const char* option;  // as the user types it
  std::function<void(TaskParams&)> set;
  double value;
};

TEST(TaskParams, DefaultsArePapersAndValid) {
  const TaskParams p;
  EXPECT_NO_THROW(p.validate());
  EXPECT_NO_THROW(p.validate_box());
  EXPECT_EQ(p.N, 1024);
  EXPECT_EQ(p.dt, 0.02);
  EXPECT_EQ(p.strain, 150);
  EXPECT_EQ(p.transient, 20);
  EXPECT_EQ(p.size_ratio, 1.4);
}

TEST(TaskParams, ValidateRefusesEachOutOfRangeValueNamingOptionValueAndRange) {
  const std::vector<BadValue> bad = {
      {"-phi", [](TaskParams& p) { p.phi = 1.5; }, 1.5},
      {"-phi", [](TaskParams& p) { p.phi = 0; }, 0},
      {"-N", [](TaskParams& p) { p.N = 63; }, 63},
      {"-N", [](TaskParams& p) { p.N = 0; }, 0},
      {"-transient", [](TaskParams& p) { p.transient = 150; }, 150},
      {"-transient", [](TaskParams& p) { p.transient = -1; }, -1},
      {"-gdot", [](TaskParams& p) { p.gdot = 0; }, 0},
      {"-gdot", [](TaskParams& p) { p.gdot = -1e-4; }, -1e-4},
      {"-dt", [](TaskParams& p) { p.dt = 0; }, 0},
      {"-dt", [](TaskParams& p) { p.dt = -0.02; }, -0.02},
      {"-alpha", [](TaskParams& p) { p.alpha = -0.5; }, -0.5},
      {"-strain", [](TaskParams& p) { p.strain = -3; }, -3},
      {"-sample_every", [](TaskParams& p) { p.sample_every = 0; }, 0},
      {"-sample_every", [](TaskParams& p) { p.sample_every = 200; }, 200},
      {"-skin", [](TaskParams& p) { p.skin = 0; }, 0},
      {"-size_ratio", [](TaskParams& p) { p.size_ratio = 0.5; }, 0.5},
      {"-relax_target", [](TaskParams& p) { p.relax_target = 1.0; }, 1.0},
  };
  for (const BadValue& b : bad) {
    TaskParams p;
    b.set(p);
    const std::string m = refusal([&] { p.validate(); });
    ASSERT_FALSE(m.empty()) << b.option << " = " << b.value << " was accepted";
    EXPECT_NE(m.find(std::string(b.option) + " "), std::string::npos) << m;
    EXPECT_NE(m.find(std::string(b.option) + " " + str(b.value)), std::string::npos) << m;
    EXPECT_NE(m.find("range"), std::string::npos) << m;
    // The message names that option, not another one first.
    EXPECT_EQ(m.find(" -"), m.find(std::string(" ") + b.option)) << m;
  }
  // NaN is refused too (comparisons with NaN are false: the checks must be written for it).
  TaskParams p;
  p.phi = std::nan("");
  EXPECT_NE(refusal([&] { p.validate(); }).find("-phi"), std::string::npos);
}

TEST(TaskParams, ValidateBoxNamesTheSmallestNThatWorks) {
  struct Case {
    double alpha, phi;
    long long N;
  };
  for (const Case k : {Case{4.0, 0.9, 16}, Case{4.0, 0.5, 14}, Case{1.0, 0.85, 8},
                       Case{0.01, 0.85, 4}, Case{0.0, 0.84, 2}}) {
    TaskParams p;
    p.alpha = k.alpha, p.phi = k.phi, p.N = k.N;
    EXPECT_NO_THROW(p.validate());
    const std::string m = refusal([&] { p.validate_box(); });
    ASSERT_FALSE(m.empty()) << "N " << k.N << " alpha " << k.alpha << " accepted";
    EXPECT_NE(m.find("-N"), std::string::npos) << m;
    const std::string key = "smallest N that works is ";
    const std::size_t at = m.find(key);
    ASSERT_NE(at, std::string::npos) << m;
    const long long n_min = std::atoll(m.c_str() + at + key.size());
    ASSERT_GT(n_min, k.N) << m;
    EXPECT_EQ(n_min % 2, 0);
    // That N passes, and the even N below it does not.
    p.N = n_min;
    EXPECT_NO_THROW(p.validate_box()) << m;
    p.N = n_min - 2;
    EXPECT_FALSE(refusal([&] { p.validate_box(); }).empty())
        << "N " << n_min - 2 << " passes: " << m;
    // Independently: the box of n_min is at least twice 2 (A + R)_max + skin.
    const double area = 0.5 * (0.25 + 0.49) * (kPi + 4 * k.alpha);  // mean particle area
    const double L = std::sqrt(double(n_min) * area / k.phi);
    EXPECT_GE(L * (1 + 1e-12), 2 * (2 * 0.7 * (1 + k.alpha) + p.skin));
  }
}

TEST(TaskParams, ScheduleArithmetic) {
  TaskParams p;
  p.gdot = 1e-2, p.dt = 0.02, p.strain = 1, p.transient = 0.2, p.sample_every = 0.05;
  // 1 / (1e-2 * 0.02) = 5000 steps; 0.2 -> 1000; 0.05 -> 250.
  EXPECT_EQ(p.total_steps(), 5000);
  EXPECT_EQ(p.transient_steps(), 1000);
  EXPECT_EQ(p.sample_interval(), 250);
  EXPECT_FALSE(p.is_sample_step(999));
  EXPECT_TRUE(p.is_sample_step(1000));
  EXPECT_FALSE(p.is_sample_step(1001));
  EXPECT_TRUE(p.is_sample_step(1250));
  EXPECT_TRUE(p.is_sample_step(4750));
  // The paper's schedule: gdot = 1e-4, strain 150 -> 7.5e7 steps; 20 -> 1e7.
  TaskParams q;
  q.gdot = 1e-4;
  EXPECT_EQ(q.total_steps(), 75000000);
  EXPECT_EQ(q.transient_steps(), 10000000);
  EXPECT_EQ(q.sample_interval(), 5000);  // 0.01 strain
  // A sampling interval below one step still samples every step.
  q.sample_every = 1e-9;
  EXPECT_EQ(q.sample_interval(), 1);
  // Rounding to the nearest step, not truncation: 0.3 / (0.1 * 0.02) = 149.99999999999997.
  TaskParams r;
  r.gdot = 0.1, r.strain = 0.3, r.transient = 0.1, r.sample_every = 0.01;
  EXPECT_EQ(r.total_steps(), 150);
  EXPECT_EQ(r.transient_steps(), 50);
  EXPECT_EQ(r.sample_interval(), 5);
}

TEST(TaskParams, SampleCountIsTheNumberOfSampleSteps) {
  TaskParams p;
  p.gdot = 1e-2, p.dt = 0.02, p.strain = 1;
  for (const double transient : {0.0, 0.2, 0.5, 0.9998})
    for (const double every : {1e-9, 0.0002, 0.02, 0.05, 0.25, 0.3, 0.5, 0.9}) {
      p.transient = transient, p.sample_every = every;
      long long count = 0;  // the steps TaskRun::advance samples at: 0 .. total - 1
      for (long long s = 0; s < p.total_steps(); ++s) count += p.is_sample_step(s) ? 1 : 0;
      EXPECT_EQ(p.sample_count(), count) << transient << " " << every;
    }
}

TEST(TaskParams, TasksOfFewerThanTwoSamplesOrTooManyStepsAreRefused) {
  TaskParams p;
  p.gdot = 1e-2, p.strain = 1, p.transient = 0.5, p.sample_every = 0.5;
  ASSERT_EQ(p.sample_count(), 1);
  std::string msg = test::error_of([&] { p.validate(); });
  EXPECT_NE(msg.find("option -sample_every 0.5 is out of range"), std::string::npos) << msg;
  EXPECT_NE(msg.find("gives 1 sample;"), std::string::npos) << msg;
  p.sample_every = 0.25;
  EXPECT_EQ(p.sample_count(), 2);
  EXPECT_NO_THROW(p.validate());
  // 1e20 / (1e-2 * 0.02) = 5e23 steps: llround would overflow; the count saturates and is refused.
  p.strain = 1e20;
  EXPECT_GT(p.total_steps(), 1LL << 50);
  msg = test::error_of([&] { p.validate(); });
  EXPECT_NE(msg.find("option -strain 1e+20 with -gdot 0.01 and -dt 0.02 is out of range"),
            std::string::npos)
      << msg;
  // 2^50 steps exactly is allowed.
  p.strain = 0x1p50 * p.gdot * p.dt;
  EXPECT_EQ(p.total_steps(), 1LL << 50);
  p.transient = 0;
  p.sample_every = p.strain / 4;
  EXPECT_NO_THROW(p.validate());
}

TaskParams short_task() {
  TaskParams p;
  p.N = 64, p.alpha = 1.0, p.phi = 0.8, p.gdot = 1e-2;
  p.strain = 1, p.transient = 0.2, p.sample_every = 0.05;
  p.seed = 2024;
  return p;
}

TEST(TaskRun, ShortRunSamplesOnScheduleAndFinishes) {
  const TaskParams p = short_task();
  TaskRun run(p);
  EXPECT_TRUE(run.relax_report().reached);
  EXPECT_EQ(run.integrator().steps(), 0);
  EXPECT_FALSE(run.finished());
  long long done = 0;
  while (!run.finished()) done += run.advance(700);  // chunks that do not divide the schedule
  EXPECT_EQ(done, 5000);
  EXPECT_EQ(run.advance(100), 0);  // nothing beyond the end
  EXPECT_EQ(run.integrator().steps(), 5000);
  EXPECT_NEAR(run.integrator().strain(), 1.0, 1e-12);
  // Samples at steps 1000, 1250, ..., 4750: strain 0.2, 0.25, ..., 0.95.
  const SampleSeries& s = run.sampler().series();
  ASSERT_EQ(s.rows(), 16u);
  const std::vector<double>& strain = s.column("strain");
  for (std::size_t k = 0; k < strain.size(); ++k)
    EXPECT_NEAR(strain[k], 0.2 + 0.05 * double(k), 1e-12) << k;
  for (double e : s.column("energy")) EXPECT_GT(e, 0.0);  // phi 0.8, alpha 1: contacts
  for (double v : s.column("deep_contacts")) EXPECT_EQ(v, 0.0);
  // The configuration stays in the central cell.
  const Configuration& c = run.integrator().configuration();
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_GE(c.y[i], -0.5 * c.box.L);
    EXPECT_LT(c.y[i], 0.5 * c.box.L);
  }
}

TEST(TaskRun, TwoIdenticalRunsAreBitForBitEqual) {
  TaskParams p = short_task();
  p.strain = 0.5, p.transient = 0.1;
  TaskRun a(p), b(p);
  a.advance(1LL << 40);
  b.advance(1000);
  b.advance(1LL << 40);
  EXPECT_TRUE(a.finished() && b.finished());
  EXPECT_TRUE(same_bits(a.state(), b.state()));
  // A different seed is a different task.
  p.seed += 1;
  TaskRun c(p);
  c.advance(1LL << 40);
  EXPECT_FALSE(same_bits(a.state().dyn.config.x, c.state().dyn.config.x));
}

TEST(TaskRun, SaveAndRestoreInProcessContinuesBitForBit) {
  const TaskParams p = short_task();
  TaskRun whole(p);
  whole.advance(1LL << 40);
  ASSERT_TRUE(whole.finished());

  // Interrupt before the transient ends and again while sampling.
  TaskRun first(p);
  first.advance(777);
  const RunState s1 = first.state();
  TaskRun second(p, s1);
  EXPECT_EQ(second.integrator().steps(), 777);
  EXPECT_TRUE(same_bits(second.state(), s1));  // restoring changes nothing
  second.advance(2500);
  const RunState s2 = second.state();
  ASSERT_GT(second.sampler().series().rows(), 0u);
  TaskRun third(p, s2);
  third.advance(1LL << 40);
  ASSERT_TRUE(third.finished());
  EXPECT_TRUE(same_bits(third.state(), whole.state()));
  EXPECT_EQ(third.sampler().series().rows(), 16u);
  EXPECT_EQ(third.integrator().list_builds(), whole.integrator().list_builds());
  EXPECT_EQ(third.relax_report().steps, whole.relax_report().steps);
}

}  // namespace
}  // namespace sphero
