// The dry-run table and the cost model behind it.
#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

#include "sphero/sweep/dry_run_table.hpp"
#include "sphero/sweep/task_cost.hpp"

namespace sphero {
namespace {

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<PlannedTask> tasks() {
  SweepSpec s;
  s.alpha = {0.01, 4};
  s.phi = {0.85};
  s.gdot = {1e-4, 1e-6};
  s.seed = {1, 12};
  s.strain_for_gdot = {{1e-6, 50}};
  return plan_tasks(s);
}

TEST(TaskCost, StepsTimesParticlesAtTheSpeed) {
  TaskParams p;  // N 1024, strain 150, gdot 1e-4, dt 0.02: 7.5e7 steps
  EXPECT_EQ(particle_steps(p), 1024.0 * 75000000.0);
  EXPECT_DOUBLE_EQ(estimated_seconds(p, 40), 1024.0 * 75000000.0 * 40e-9);
}

TEST(DryRunTable, RowsTotalsAndWallTime) {
  DryRunEstimate e;
  e.ns_per_particle_step = 50;
  e.speed_source = "speed probe: 9 chunks, 48.0 .. 55.1 ns";
  e.expected_wall_seconds = 3 * 86400;
  e.workers = 7;
  const std::string t = format_dry_run(tasks(), e);
  const std::vector<std::string> l = lines_of(t);
  EXPECT_EQ(l[0],
            "sweep: 8 tasks; cost at 50.0 ns per particle-step (speed probe: 9 chunks, 48.0 .. "
            "55.1 ns)");
  // Header, then one row per task in plan order, all the same width (right-aligned numbers).
  ASSERT_GE(l.size(), 12u);
  EXPECT_TRUE(contains(l[2], "key")) << l[2];
  for (const char* col :
       {"alpha", "phi", "gdot", "seed", "strain", "steps", "particle-steps", "hours"})
    EXPECT_TRUE(contains(l[2], col)) << col;
  for (int k = 3; k < 11; ++k) EXPECT_EQ(l[k].size(), l[2].size()) << l[k];
  // 150 / (1e-4 x 0.02) = 7.5e7 steps; x 1024 = 7.68e10 particle-steps; x 50 ns = 1.067 h.
  EXPECT_EQ(l[3],
            "1  a0.01_p0.85_g1e-04_s1    0.01  0.85  1e-04     1     150    75000000       "
            "7.680e+10  1.067");
  // -strain_for_gdot: 50 / (1e-6 x 0.02) = 2.5e9 steps, 2.56e12 particle-steps, 35.6 h.
  EXPECT_EQ(l[10],
            "8  a4_p0.85_g1e-06_s12         4  0.85  1e-06    12      50  2500000000       "
            "2.560e+12   35.6");
  EXPECT_EQ(l[12],
            "totals: 8 tasks, 1.055e+13 particle-steps, 146.5 core-hours; longest task 35.6 h "
            "(a0.01_p0.85_g1e-06_s1)");
  EXPECT_EQ(l[13], "expected wall time: 72.0 h (3.0 days) on 7 workers");
}

TEST(DryRunTable, UnknownWallTimeAndTinyTasks) {
  SweepSpec s;
  s.gdot = {0.01};
  s.base.N = 64;
  s.base.strain = 1;
  s.base.transient = 0;
  DryRunEstimate e;
  e.ns_per_particle_step = 40;
  const std::string t = format_dry_run(plan_tasks(s), e);
  EXPECT_TRUE(contains(t, "sweep: 1 task; cost at 40.0 ns per particle-step\n")) << t;
  EXPECT_TRUE(contains(t, "5000       3.200e+05  3.6e-06\n")) << t;  // hours of a tiny task
  EXPECT_TRUE(contains(t, "expected wall time: not known\n")) << t;
}

}  // namespace
}  // namespace sphero
