// End-to-end tests of sphero-run: the real program, run as separate processes (fork/exec), each
// test in a fresh temporary directory. Bit-for-bit continuation across -stop_after_steps and
// SIGTERM (mid-block, right after a neighbour-list rebuild, after a wrap of the Lees-Edwards
// strain, several splits in a row), reproducibility, refusal of bad options and files before any
// work, refusal of a restart with another model, -help, -options_file, -input_config,
// -force_dump against the contact law, and the self-description of the result file.
//
// Runs are tiny (64 particles, a few thousand steps); most of a run's wall time is the start-up
// of MPI and PETSc, so independent runs of a test are started side by side.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "processes.hpp"
#include "small_task.hpp"
#include "sphero/app/run_program.hpp"
#include "sphero/core/error.hpp"
#include "sphero/dynamics/initial_state.hpp"
#include "sphero/forces/contact.hpp"
#include "sphero/geometry/particle_order.hpp"
#include "sphero/io/checkpoint.hpp"
#include "sphero/io/config_text.hpp"
#include "sphero/io/result_file.hpp"
#include "sphero/measure/sampler.hpp"
#include "sphero/run/task_params.hpp"
#include "sphero/run/task_run.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

namespace fs = std::filesystem;
using Args = std::vector<std::string>;

// ---- files ----------------------------------------------------------------------------------

using test::slurp;
using test::spit;
bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}
std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

// ---- processes ------------------------------------------------------------------------------

using test::Child;
using test::finish;
using test::Outcome;
using test::Proc;
Proc start(const Args& args, const std::string& cwd, const std::string& log,
           const Child& child = {}) {
  return test::start_program(SPHERO_RUN_EXE, args, cwd, log, child);
}

// ---- comparisons ----------------------------------------------------------------------------

using test::expect_bits;

void expect_same_map(const ArrayMap& a, const ArrayMap& b, const std::string& what,
                     const std::string& skip = "") {
  std::vector<std::string> ka, kb;
  for (const auto& kv : a)
    if (kv.first != skip) ka.push_back(kv.first);
  for (const auto& kv : b)
    if (kv.first != skip) kb.push_back(kv.first);
  ASSERT_EQ(ka, kb) << what;
  for (const std::string& k : ka) expect_bits(a.at(k), b.at(k), what + " " + k);
}

// The results <a>.h5 and <b>.h5 and their final configurations are the same bit for bit (the
// wall-clock time excepted).
void expect_same_results(const std::string& a, const std::string& b) {
  const std::string ca = slurp(a + ".final.txt"), cb = slurp(b + ".final.txt");
  EXPECT_FALSE(ca.empty()) << a;
  EXPECT_TRUE(ca == cb) << "final configurations differ: " << a << " vs " << b;
  const ArrayMap sa = read_result_group(a, "series");
  ASSERT_FALSE(sa.empty());
  EXPECT_FALSE(sa.begin()->second.empty());
  expect_same_map(sa, read_result_group(b, "series"), "series");
  const ArrayMap va = read_result_group(a, "averages");
  ASSERT_EQ(va.count("value"), 1u);
  expect_same_map(va, read_result_group(b, "averages"), "averages");
  expect_same_map(read_result_group(a, "measurements/contacts"),
                  read_result_group(b, "measurements/contacts"), "measurements");
  expect_same_map(read_result_attributes(a, "run"), read_result_attributes(b, "run"), "run",
                  "wall_seconds");
  expect_same_map(read_result_attributes(a, "parameters"), read_result_attributes(b, "parameters"),
                  "parameters");
}

// The names of /averages (strings, which read_result_group leaves out).
std::vector<std::string> average_names(const std::string& path) {
  return read_result_strings(path, "averages/name");
}

// ---- the task ---------------------------------------------------------------------------------

TaskParams small_params() {
  return test::small_task();
}
Args task_args(const TaskParams& p) {
  return {"-N",
          std::to_string(p.N),
          "-alpha",
          num(p.alpha),
          "-phi",
          num(p.phi),
          "-gdot",
          num(p.gdot),
          "-strain",
          num(p.strain),
          "-transient",
          num(p.transient),
          "-sample_every",
          num(p.sample_every),
          "-block_samples",
          std::to_string(p.block_samples),
          "-seed",
          std::to_string(p.seed)};
}
Args operator+(Args a, const Args& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

class SpheroRun : public test::TempDirTest {
 protected:
  void SetUp() override {
    // Open MPI refuses to run as root without these; the singleton needs no daemon.
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    ::setenv("OMPI_MCA_ess_singleton_isolated", "1", 1);
    TempDirTest::SetUp();
  }

  // Runs the program with the output <name>.h5 (log <name>.log).
  Proc start_task(const Args& args, const std::string& name, const std::string& log_tag = "",
                  const Child& child = {}) {
    return start(args + Args{"-output", file(name + ".h5")}, dir_, file(name + log_tag + ".log"),
                 child);
  }
  Outcome run_task(const Args& args, const std::string& name, const std::string& log_tag = "",
                   const Child& child = {}) {
    Proc p = start_task(args, name, log_tag, child);
    return finish(p);
  }
  // Waits until the log of `p` says `text`.
  void wait_for(const Proc& p, const std::string& text) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!contains(slurp(p.log), text)) {
      ASSERT_LT(std::chrono::steady_clock::now(), deadline) << slurp(p.log);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  // Several independent runs side by side: {args, output name, log tag}.
  struct Job {
    Args args;
    std::string name, tag;
  };
  std::vector<Outcome> run_all(const std::vector<Job>& jobs) {
    std::vector<Proc> procs;
    for (const Job& j : jobs) procs.push_back(start_task(j.args, j.name, j.tag));
    std::vector<Outcome> out;
    for (Proc& p : procs) out.push_back(finish(p));
    return out;
  }
  // Files in the directory other than logs.
  std::vector<std::string> non_log_files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().extension() != ".log" && e.path().extension() != ".ompi")  // MPI session dirs
        out.push_back(e.path().filename().string());
    return out;
  }

  // A straight run ("straight") and the same task split: one invocation with -stop_after_steps k
  // per entry of `splits` (each exits 75 with a checkpoint and no result), then one without it
  // ("split"). The two give the same results bit for bit. Returns the checkpoint after each split.
  std::vector<Checkpoint> split_run(const TaskParams& p, const std::vector<long long>& splits) {
    const Args args = task_args(p);
    const std::string chk = file("split.h5.chk");
    Proc straight = start_task(args, "straight");  // side by side with the split run
    std::vector<Checkpoint> cks;
    long long done = 0;
    for (std::size_t k = 0; k < splits.size(); ++k) {
      const long long before = done;
      done += splits[k];
      const Outcome o = run_task(args + Args{"-stop_after_steps", std::to_string(splits[k])},
                                 "split", "_" + std::to_string(k));
      EXPECT_EQ(o.code, kExitInterrupted) << o.out;
      EXPECT_TRUE(contains(o.out, "-stop_after_steps reached: checkpoint written to " + chk +
                                      " at step " + std::to_string(done)))
          << o.out;
      if (k > 0) {
        EXPECT_TRUE(
            contains(o.out, "continuing from " + chk + " at step " + std::to_string(before)))
            << o.out;
      }
      EXPECT_FALSE(fs::exists(file("split.h5"))) << "a result before the end of the task";
      cks.push_back(read_checkpoint(chk));
      EXPECT_EQ(cks.back().state.dyn.step, done);
    }
    const Outcome last = run_task(args, "split", "_last");
    EXPECT_EQ(last.code, kExitOk) << last.out;
    EXPECT_TRUE(contains(last.out, "continuing from " + chk + " at step " + std::to_string(done)))
        << last.out;
    const Outcome s = finish(straight);
    EXPECT_EQ(s.code, kExitOk) << s.out;
    EXPECT_FALSE(contains(s.out, "continuing")) << s.out;
    expect_same_results(file("straight.h5"), file("split.h5"));
    EXPECT_EQ(read_result_attributes(file("split.h5"), "run").at("steps")[0],
              double(p.total_steps()));
    return cks;
  }
};

// The checkpoint a program wrote holds the state of the same task run in this process.
void expect_same_state(const RunState& a, const RunState& b) {
  const Configuration &ca = a.dyn.config, &cb = b.dyn.config;
  EXPECT_EQ(a.dyn.step, b.dyn.step);
  expect_bits({a.dyn.strain, ca.box.L, ca.box.gamma}, {b.dyn.strain, cb.box.L, cb.box.gamma},
              "strain, L, gamma");
  expect_bits(ca.x, cb.x, "x");
  expect_bits(ca.y, cb.y, "y");
  expect_bits(ca.ux, cb.ux, "ux");
  expect_bits(ca.theta, cb.theta, "theta");
  expect_bits(a.dyn.dnx, b.dyn.dnx, "dnx");
  expect_bits(a.dyn.list_ref.x, b.dyn.list_ref.x, "list x");
  EXPECT_EQ(a.dyn.list_ref.builds, b.dyn.list_ref.builds);
  expect_same_map(a.measurements, b.measurements, "measurements");
}

// ---- 1. bit-for-bit continuation in separate processes ----------------------------------------

TEST_F(SpheroRun, ContinuationMidBlockIsBitForBit) {
  const TaskParams p = small_params();
  const long long k = 2345;  // samples at 1000, 1100, ...: 14 done, mid-way through block 2 of 8
  ASSERT_FALSE(p.is_sample_step(k));
  ASSERT_NE(((k - p.transient_steps()) / p.sample_interval() + 1) % p.block_samples, 0);
  ASSERT_NE(k % 200, 0);  // not at the end of one of the program's chunks of steps either
  split_run(p, {k});
}

TEST_F(SpheroRun, ContinuationRightAfterAListRebuildIsBitForBit) {
  const TaskParams p = small_params();
  TaskRun r(p);
  r.advance(2000);
  const long long builds = r.integrator().list_builds();
  while (r.integrator().list_builds() == builds) ASSERT_EQ(r.advance(1), 1) << "no rebuild";
  const long long k = r.integrator().steps();  // the step before this one rebuilt the list
  const std::vector<Checkpoint> cks = split_run(p, {k});
  ASSERT_EQ(cks.size(), 1u);
  EXPECT_EQ(cks[0].state.dyn.list_ref.builds, builds + 1);
  expect_same_state(cks[0].state, r.state());
}

TEST_F(SpheroRun, ContinuationAfterAStrainWrapIsBitForBit) {
  TaskParams p = small_params();
  p.gdot = 0.05;  // gamma gains 0.001 a step and wraps from 1/2 to -1/2 after 500 steps
  p.strain = 1.5;
  TaskRun r(p);
  double gamma = r.integrator().configuration().box.gamma;
  while (true) {
    ASSERT_EQ(r.advance(1), 1) << "gamma never wrapped";
    const double g = r.integrator().configuration().box.gamma;
    if (g < gamma) break;
    gamma = g;
  }
  const long long k = r.integrator().steps();  // the first step after the wrap
  const std::vector<Checkpoint> cks = split_run(p, {k});
  ASSERT_EQ(cks.size(), 1u);
  EXPECT_LT(cks[0].state.dyn.config.box.gamma, -0.49);
  EXPECT_GT(cks[0].state.dyn.strain, 0.5);
  expect_same_state(cks[0].state, r.state());
}

TEST_F(SpheroRun, ContinuationAcrossSeveralSplitsIsBitForBit) {
  // In the transient, then in the sampled part, then to the end: three invocations.
  const std::vector<Checkpoint> cks = split_run(small_params(), {777, 1500});
  ASSERT_EQ(cks.size(), 2u);
  EXPECT_EQ(cks[0].state.dyn.step, 777);
  EXPECT_EQ(cks[1].state.dyn.step, 2277);
}

// ---- 2. reproducibility -----------------------------------------------------------------------

TEST_F(SpheroRun, TwoStraightRunsAreIdentical) {
  const Args args = task_args(small_params());
  const std::vector<Outcome> o = run_all({{args, "a", ""}, {args, "b", ""}});
  ASSERT_EQ(o[0].code, kExitOk) << o[0].out;
  ASSERT_EQ(o[1].code, kExitOk) << o[1].out;
  expect_same_results(file("a.h5"), file("b.h5"));
}

// The finished state is checkpointed before the result is written: a result lost after the run
// (deleted here; a full disk in practice) is written again from the checkpoint without stepping.
TEST_F(SpheroRun, ALostResultIsRewrittenFromTheFinishedCheckpoint) {
  const Args args = task_args(small_params());
  const std::vector<Outcome> o = run_all({{args, "a", ""}, {args, "b", ""}});
  ASSERT_EQ(o[0].code, kExitOk) << o[0].out;
  ASSERT_EQ(o[1].code, kExitOk) << o[1].out;
  fs::remove(file("b.h5"));
  fs::remove(file("b.h5.final.txt"));
  const Outcome again = run_task(args, "b", "_again");
  ASSERT_EQ(again.code, kExitOk) << again.out;
  EXPECT_TRUE(contains(again.out, "continuing from")) << again.out;
  EXPECT_FALSE(contains(again.out, "start-up relaxation")) << again.out;
  expect_same_results(file("a.h5"), file("b.h5"));
}

// ---- 3. SIGTERM -------------------------------------------------------------------------------

TEST_F(SpheroRun, SigtermWritesACheckpointAndTheContinuationIsExact) {
  TaskParams p = small_params();
  p.strain = 10;  // 50000 steps: long enough to be caught shearing
  p.transient = 0.5;
  const Args args = task_args(p);
  Proc straight = start_task(args, "straight");
  Proc run = start_task(args, "split", "_0");
  // The line after the start-up relaxation: shearing begins.
  wait_for(run, "start-up relaxation");
  ASSERT_EQ(::kill(run.pid, SIGTERM), 0);
  const Outcome o = finish(run);
  ASSERT_EQ(o.code, kExitInterrupted) << o.out;
  EXPECT_TRUE(contains(o.out, "signal " + std::to_string(SIGTERM) + ": checkpoint written to " +
                                  file("split.h5.chk")))
      << o.out;
  EXPECT_FALSE(fs::exists(file("split.h5")));
  const Checkpoint ck = read_checkpoint(file("split.h5.chk"));
  EXPECT_GT(ck.state.dyn.step, 0);
  EXPECT_LT(ck.state.dyn.step, p.total_steps());
  const Outcome c = run_task(args, "split", "_1");
  ASSERT_EQ(c.code, kExitOk) << c.out;
  EXPECT_TRUE(contains(c.out, "continuing from " + file("split.h5.chk") + " at step " +
                                  std::to_string(ck.state.dyn.step)))
      << c.out;
  const Outcome s = finish(straight);
  ASSERT_EQ(s.code, kExitOk) << s.out;
  expect_same_results(file("straight.h5"), file("split.h5"));
}

// ---- 4. refusals before any work --------------------------------------------------------------

TEST_F(SpheroRun, BadOptionsAreRefusedBeforeAnyWork) {
  struct Case {
    Args args;
    std::vector<std::string> said;  // in the message
  };
  const std::vector<Case> cases = {
      {{"-phi", "1.2"}, {"option -phi 1.2", "0 < phi < 1"}},
      {{"-phi", "0"}, {"option -phi 0 ", "0 < phi < 1"}},
      {{"-alpha", "-1"}, {"option -alpha -1", "0 <= alpha <= 100"}},
      {{"-gdot", "0"}, {"option -gdot 0", "0 < gdot <= 1"}},
      {{"-gdot", "1.5"}, {"option -gdot 1.5", "0 < gdot <= 1"}},
      {{"-N", "63"}, {"option -N 63", "an even number, 2 <= N <= 16777216"}},
      {{"-dt", "0"}, {"option -dt 0", "0 < dt <= 0.1"}},
      {{"-dt", "0.2"}, {"option -dt 0.2", "0 < dt <= 0.1"}},
      {{"-transient", "1"}, {"option -transient 1", "0 <= transient < strain"}},
      {{"-transient", "3"}, {"option -transient 3", "0 <= transient < strain"}},
      {{"-sample_every", "0"},
       {"option -sample_every 0", "0 < sample_every <= strain - transient"}},
      {{"-sample_every", "0.9"},
       {"option -sample_every 0.9", "0 < sample_every <= strain - transient"}},
      {{"-seed", "-3"}, {"option -seed -3", "0 <= seed <= 2^53"}},
      {{"-seed", "abc"}, {"option -seed abc", "0 <= seed <= 2^53"}},
      {{"-seed", "9007199254740993"}, {"option -seed 9007199254740993", "0 <= seed <= 2^53"}},
      {{"-phii", "0.8"}, {"unknown option -phii 0.8", "-help"}},
      {{"-phi", "0.8x"}, {"option -phi '0.8x' is not a number"}},
      {{"-N", "abc"}, {"option -N 'abc' is not an integer"}},
      {{"-series_every", "2.5"}, {"option -series_every '2.5' is not an integer"}},
      // Fewer than two samples: no error bar; refused before the run, not after it.
      {{"-transient", "0.5", "-sample_every", "0.5"},
       {"option -sample_every 0.5 is out of range", "it gives 1 sample;", "at least 2"}},
      // The step count overflowed in llround and the task ran 0 steps.
      {{"-strain", "1e20"},
       {"option -strain 1e+20 with -gdot 0.01 and -dt 0.02 is out of range", "at most 2^50"}},
      // A subnormal rate is a number (the range check speaks for it); an overflow is not.
      {{"-gdot", "1e-320"}, {"option -strain 1 with -gdot 1e-320", "at most 2^50"}},
      {{"-gdot", "1e400"}, {"option -gdot '1e400' is too large for a double"}},
      // 8 particles at phi 0.8, alpha 1: L = 5.14 < 2 (2 (A + R)_max + skin) = 6.2.
      {{"-N", "8"},
       {"option -N 8 is too small", "must be at least 6.2", "the smallest N that works is 12"}},
  };
  const Args base = task_args(small_params());
  std::vector<Job> jobs;
  for (std::size_t k = 0; k < cases.size(); ++k)
    jobs.push_back({base + cases[k].args, "r" + std::to_string(k), ""});
  const std::vector<Outcome> o = run_all(jobs);
  for (std::size_t k = 0; k < cases.size(); ++k) {
    EXPECT_EQ(o[k].code, kExitBadInput) << cases[k].args[0] << " " << cases[k].args[1] << "\n"
                                        << o[k].out;
    EXPECT_FALSE(contains(o[k].out, "placing")) << o[k].out;
    for (const std::string& s : cases[k].said) EXPECT_TRUE(contains(o[k].out, s)) << o[k].out;
    EXPECT_FALSE(contains(o[k].out, "start-up relaxation")) << o[k].out;
  }
  EXPECT_EQ(non_log_files(), std::vector<std::string>{}) << "a refused run left files";

  // The N named is the smallest that works.
  TaskParams p = small_params();
  p.N = 12;
  EXPECT_NO_THROW(p.validate_box());
  p.N = 10;
  EXPECT_THROW(p.validate_box(), Error);
}

// ---- 5. restarts with other model options -------------------------------------------------------

TEST_F(SpheroRun, RestartWithOtherModelOptionsIsRefusedAndExtendingTheStrainWorks) {
  const TaskParams p = small_params();
  const Args args = task_args(p);
  TaskParams longer = p;
  longer.strain = 1.5;
  std::vector<Outcome> o = run_all({{args + Args{"-stop_after_steps", "1500"}, "stopped", ""},
                                    {args, "finished", ""},
                                    {task_args(longer), "straight", ""}});
  ASSERT_EQ(o[0].code, kExitInterrupted) << o[0].out;
  ASSERT_EQ(o[1].code, kExitOk) << o[1].out;
  ASSERT_EQ(o[2].code, kExitOk) << o[2].out;
  const std::string ck_stopped = slurp(file("stopped.h5.chk"));
  const std::string ck_finished = slurp(file("finished.h5.chk"));

  struct Case {
    Args args;
    std::string name, said;
  };
  const std::vector<Case> refused = {
      {task_args(p) + Args{"-phi", "0.81"}, "stopped", "-phi is 0.81"},
      {task_args(p) + Args{"-alpha", "1.5"}, "stopped", "-alpha is 1.5"},
      {task_args(p) + Args{"-seed", "2"}, "stopped", "-seed is 2"},
      {task_args(p) + Args{"-gdot", "0.02"}, "stopped", "-gdot is 0.02"},
      {task_args(p) + Args{"-strain", "0.5"}, "finished", "-strain 0.5"},
  };
  std::vector<Job> jobs;
  for (std::size_t k = 0; k < refused.size(); ++k)
    jobs.push_back({refused[k].args, refused[k].name, "_refused" + std::to_string(k)});
  o = run_all(jobs);
  for (std::size_t k = 0; k < refused.size(); ++k) {
    EXPECT_EQ(o[k].code, kExitBadInput) << o[k].out;
    EXPECT_TRUE(contains(o[k].out, refused[k].said)) << o[k].out;
    EXPECT_TRUE(contains(o[k].out, k < 4 ? "refusing to continue with other model options"
                                         : "is below the strain already done"))
        << o[k].out;
    EXPECT_TRUE(contains(o[k].out, "checkpoint '" + file(refused[k].name + ".h5.chk") + "'"))
        << o[k].out;
  }
  EXPECT_FALSE(fs::exists(file("stopped.h5")));
  EXPECT_EQ(slurp(file("stopped.h5.chk")), ck_stopped)
      << "a refused restart touched the checkpoint";
  EXPECT_EQ(slurp(file("finished.h5.chk")), ck_finished);

  // A finished run extended to strain 1.5 continues from its last checkpoint and ends where a
  // straight run to 1.5 does.
  const Outcome e = run_task(task_args(longer), "finished", "_extended");
  ASSERT_EQ(e.code, kExitOk) << e.out;
  EXPECT_TRUE(contains(e.out, "continuing from " + file("finished.h5.chk") + " at step " +
                                  std::to_string(p.total_steps())))
      << e.out;
  expect_same_results(file("straight.h5"), file("finished.h5"));
  EXPECT_EQ(read_result_attributes(file("finished.h5"), "run").at("steps")[0],
            double(longer.total_steps()));
}

// ---- 6. -help -----------------------------------------------------------------------------------

TEST_F(SpheroRun, HelpListsEveryOptionWithItsHelpText) {
  const Outcome o = run_task({"-help"}, "help");
  ASSERT_EQ(o.code, kExitOk) << o.out;
  const std::vector<std::pair<std::string, std::string>> options = {
      {"alpha", "Asphericity A/R"},
      {"phi", "Packing fraction"},
      {"gdot", "Shear strain rate"},
      {"seed", "Seed of the random initial placement"},
      {"N", "Number of particles"},
      {"size_ratio", "Radius ratio R_big/R_small"},
      {"dt", "Heun time step"},
      {"strain", "Total shear strain"},
      {"transient", "Strain discarded before sampling"},
      {"sample_every", "Strain between samples"},
      {"skin", "Neighbour-list skin"},
      {"relax_max_motion", "Start-up relaxation"},
      {"relax_target", "Start-up relaxation"},
      {"relax_max_steps", "Start-up relaxation"},
      {"side_weight", "side-to-side contact in the rattler rule"},
      {"cap_bins", "P(vartheta) bins on each cap"},
      {"flat_bins", "P(vartheta) bins on the flat side"},
      {"theta_bins", "P(theta) bins"},
      {"block_samples", "Samples per block"},
      {"output", "HDF5 result file"},
      {"checkpoint", "Checkpoint file"},
      {"input_config", "Start from this text configuration"},
      {"final_config", "Write the final configuration"},
      {"force_dump", "force and torque"},
      {"checkpoint_every", "Wall-clock seconds between checkpoints"},
      {"progress_every", "Wall-clock seconds between progress lines"},
      {"series_every", "every k-th sample"},
      {"restart", "Continue from the checkpoint"},
      {"stop_after_steps", "Write a checkpoint and stop"},
  };
  std::map<std::string, std::string> lines;  // option -> its help line
  std::istringstream in(o.out);
  for (std::string line; std::getline(in, line);) {
    const std::size_t dash = line.find_first_not_of(' ');
    if (dash == std::string::npos || dash == 0 || line[dash] != '-') continue;
    const std::size_t end = line.find_first_of(" :", dash);
    if (end != std::string::npos) lines[line.substr(dash + 1, end - dash - 1)] = line;
  }
  for (const auto& [name, help] : options) {
    ASSERT_EQ(lines.count(name), 1u) << "-" << name << " is not listed:\n" << o.out;
    EXPECT_TRUE(contains(lines[name], help)) << lines[name];
  }
  EXPECT_EQ(non_log_files(), std::vector<std::string>{});
}

// ---- 7. -options_file ---------------------------------------------------------------------------

TEST_F(SpheroRun, OptionsFileGivesTheSameResultAsTheCommandLine) {
  const Args args = task_args(small_params());
  std::string text = "# the task of the command-line run\n";
  for (std::size_t k = 0; k + 1 < args.size(); k += 2) text += args[k] + " " + args[k + 1] + "\n";
  spit(file("task.opts"), text);
  const std::vector<Outcome> o =
      run_all({{args, "cmdline", ""}, {{"-options_file", file("task.opts")}, "optfile", ""}});
  ASSERT_EQ(o[0].code, kExitOk) << o[0].out;
  ASSERT_EQ(o[1].code, kExitOk) << o[1].out;
  expect_same_results(file("cmdline.h5"), file("optfile.h5"));
}

// ---- 8. -input_config ---------------------------------------------------------------------------

TEST_F(SpheroRun, InputConfigIsUsedAndCheckedAgainstTheOptions) {
  const TaskParams p = small_params();
  const Args args = task_args(p);
  const Outcome o = run_task(args, "first");
  ASSERT_EQ(o.code, kExitOk) << o.out;
  const std::string start = file("first.h5.final.txt");
  ASSERT_TRUE(fs::exists(start));

  // Malformed copies: a field that is not a number on line 6, a file one particle short.
  std::vector<std::string> lines;
  {
    std::istringstream in(slurp(start));
    for (std::string l; std::getline(in, l);) lines.push_back(l);
  }
  ASSERT_EQ(lines.size(), 3u + 64u);  // comment, header, comment, 64 particles
  ASSERT_EQ(lines[1].substr(0, 2), "L ");
  std::string bad, shorter;
  for (std::size_t k = 0; k < lines.size(); ++k) {
    bad += (k == 5 ? std::string("1.5 2.5 oops 0.5 0.5") : lines[k]) + "\n";
    if (k + 1 < lines.size()) shorter += lines[k] + "\n";
  }
  spit(file("bad.txt"), bad);
  spit(file("short.txt"), shorter);

  TaskParams p_n = p, p_phi = p;
  p_n.N = 128;
  p_phi.phi = 0.81;
  const std::vector<Outcome> r = run_all({
      {args + Args{"-input_config", start}, "second", ""},
      {task_args(p_n) + Args{"-input_config", start}, "other_n", ""},
      {task_args(p_phi) + Args{"-input_config", start}, "other_phi", ""},
      {args + Args{"-input_config", file("bad.txt")}, "bad", ""},
      {args + Args{"-input_config", file("short.txt")}, "short", ""},
      {args + Args{"-input_config", file("missing.txt")}, "missing", ""},
  });
  ASSERT_EQ(r[0].code, kExitOk) << r[0].out;
  EXPECT_EQ(read_result_attributes(file("second.h5"), "run").at("steps")[0],
            double(p.total_steps()));
  // It sheared on from the file's configuration, not from the seed's: it ends elsewhere.
  EXPECT_NE(slurp(file("second.h5.final.txt")), slurp(start));
  EXPECT_NE(slurp(file("second.h5.final.txt")), slurp(file("first.h5.final.txt")));

  const std::vector<std::pair<std::size_t, std::vector<std::string>>> refused = {
      {1, {"configuration '" + start + "'", "has 64 particles, but -N is 128"}},
      {2, {"configuration '" + start + "'", "differs from -phi 0.81"}},
      {3, {"configuration '" + file("bad.txt") + "', line 6", "theta 'oops' is not a number"}},
      {4, {"configuration '" + file("short.txt") + "'", "after 63 of the N = 64 particles"}},
      {5, {"configuration '" + file("missing.txt") + "'", "cannot open"}},
  };
  for (const auto& [k, said] : refused) {
    EXPECT_EQ(r[k].code, kExitBadInput) << r[k].out;
    for (const std::string& s : said) EXPECT_TRUE(contains(r[k].out, s)) << r[k].out;
  }
  for (const char* name : {"other_n", "other_phi", "bad", "short", "missing"}) {
    EXPECT_FALSE(fs::exists(file(std::string(name) + ".h5"))) << name;
    EXPECT_FALSE(fs::exists(file(std::string(name) + ".h5.chk"))) << name;
  }
}

// ---- 9. -force_dump -----------------------------------------------------------------------------

// A file whose spines cross is refused before any step, naming the file and the particles.
TEST_F(SpheroRun, InputConfigWithCrossedSpinesIsRefusedNamingTheFile) {
  spit(file("x.txt"), "L 20 gamma 0 N 2\n0 0 0 0.5 0.5\n0.1 0.2 1.5707963 0.5 0.5\n");
  const double phi = 2 * 0.25 * (kPi + 4) / 400;
  char phis[64];
  std::snprintf(phis, sizeof phis, "%.17g", phi);
  const Outcome o = run_task(
      {"-N", "2", "-alpha", "1", "-size_ratio", "1", "-phi", phis, "-input_config", file("x.txt")},
      "x");
  EXPECT_EQ(o.code, kExitBadInput) << o.out;
  EXPECT_TRUE(contains(o.out, "configuration '" + file("x.txt") + "'")) << o.out;
  EXPECT_TRUE(contains(o.out, "crossed spines (particles 0 and 1)")) << o.out;
  EXPECT_FALSE(fs::exists(file("x.h5"))) << o.out;
}

TEST_F(SpheroRun, ForceDumpOfTwoParticlesFollowsTheContactLaw) {
  // L = 10 >= 2 (2 (A + R) + skin) = 4.6. i lies along x at (9.9, 0); j stands upright at
  // (0.1, 1.3), and its image at (10.1, 1.3) across the x boundary touches i's flat side with its
  // lower tip (10.1, 0.8): r = 0.8, d = 1, |F| = (1/d)(1 - r/d) = 0.2, pushing i down.
  const double L = 10, R = 0.5, A = 0.5;
  const double xi = 9.9, yi = 0, ti = 0, xj = 0.1, yj = 1.3, tj = kPi / 2;
  std::ostringstream cfg;
  cfg.precision(17);
  cfg << "# two touching spherocylinders\nL " << L << " gamma 0 N 2\n"
      << xi << " " << yi << " " << ti << " " << R << " " << A << "\n"
      << xj << " " << yj << " " << tj << " " << R << " " << A << "\n";
  spit(file("two.txt"), cfg.str());
  const double phi = 2 * R * R * (kPi + 4 * A / R) / (L * L);
  const Outcome o = run_task({"-N", "2", "-alpha", "1", "-size_ratio", "1", "-phi", num(phi),
                              "-input_config", file("two.txt"), "-force_dump", file("dump.txt")},
                             "dump");
  ASSERT_EQ(o.code, kExitOk) << o.out;
  EXPECT_TRUE(contains(o.out, "wrote forces")) << o.out;
  EXPECT_FALSE(fs::exists(file("dump.h5")));
  EXPECT_FALSE(fs::exists(file("dump.h5.chk")));

  std::vector<std::vector<double>> rows;
  double energy = -1, contacts = -1;
  std::istringstream in(slurp(file("dump.txt")));
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("# energy ", 0) == 0) {
      EXPECT_EQ(std::sscanf(line.c_str(), "# energy %lf contacts %lf", &energy, &contacts), 2);
    }
    if (line.empty() || line[0] == '#') continue;
    std::istringstream l(line);
    std::vector<double> v;
    for (double x; l >> x;) v.push_back(x);
    rows.push_back(v);
  }
  ASSERT_EQ(rows.size(), 2u);
  ASSERT_EQ(rows[0].size(), 7u);  // i x y theta fx fy tau
  ASSERT_EQ(rows[1].size(), 7u);
  EXPECT_EQ(contacts, 1);
  EXPECT_NEAR(energy, 0.5 * 0.2 * 0.2, 1e-14);

  // The contact law, evaluated here for the nearest image (d = r_i - r_j = (-0.2, -1.3)).
  const SpinePair pair{
      xi - (xj + L), yi - yj, std::cos(ti), std::sin(ti), std::cos(tj), std::sin(tj), A, A};
  Contact c;
  ASSERT_EQ(evaluate_contact(pair, R, R, c), ContactStatus::Touching);
  const double fxi = rows[0][4], fyi = rows[0][5], ti_ = rows[0][6];
  const double fxj = rows[1][4], fyj = rows[1][5], tj_ = rows[1][6];
  EXPECT_NEAR(fxi, c.fx, 1e-14);
  EXPECT_NEAR(fyi, c.fy, 1e-14);
  EXPECT_NEAR(ti_, c.torque_i, 1e-14);
  EXPECT_NEAR(tj_, c.torque_j, 1e-14);
  // Newton's third law, and the hand-computed contact: F_i = (0, -0.2); the arm of i is
  // (0.2, 0.4), tau_i = 0.2 (-0.2) = -0.04; the force on j runs along its spine, tau_j = 0.
  EXPECT_EQ(fxi, -fxj);
  EXPECT_EQ(fyi, -fyj);
  EXPECT_NEAR(fxi, 0, 1e-14);
  EXPECT_NEAR(fyi, -(1 / (2 * R)) * (1 - 0.8 / (2 * R)), 1e-14);
  EXPECT_NEAR(ti_, -0.04, 1e-14);
  EXPECT_NEAR(tj_, 0, 1e-14);
}

// The integrator keeps its particles sorted along the cell grid (an internal order); the force
// dump and the final configuration name them by the user's labels: the dump of the seed's start
// is the relaxed placement line for line, and the final configuration is the state of the same
// task run here, put back into labels (not its internal order).
TEST_F(SpheroRun, ForceDumpAndFinalConfigurationAreInTheUsersLabels) {
  const TaskParams p = small_params();
  const Args args = task_args(p);
  const std::vector<Outcome> r =
      run_all({{args + Args{"-force_dump", file("seed_dump.txt")}, "dump", ""}, {args, "run", ""}});
  ASSERT_EQ(r[0].code, kExitOk) << r[0].out;
  ASSERT_EQ(r[1].code, kExitOk) << r[1].out;

  PlacementParams pp;
  pp.N = std::size_t(p.N), pp.alpha = p.alpha, pp.phi = p.phi, pp.seed = p.seed;
  pp.size_ratio = p.size_ratio;
  Configuration start = random_placement(pp);
  RelaxParams rp;
  rp.dt = p.dt, rp.max_motion = p.relax_max_motion, rp.target_r_over_d = p.relax_target;
  rp.max_steps = p.relax_max_steps, rp.skin = p.skin;
  startup_relaxation(start, rp);
  std::istringstream in(slurp(file("seed_dump.txt")));
  std::size_t rows = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    double i = -1, x = 0, y = 0, th = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf %lf %lf %lf", &i, &x, &y, &th), 4) << line;
    ASSERT_EQ(i, double(rows));
    EXPECT_EQ(x, start.x[rows]) << rows;  // %.17g: exact
    EXPECT_EQ(y, start.y[rows]) << rows;
    EXPECT_EQ(th, start.theta[rows]) << rows;
    ++rows;
  }
  EXPECT_EQ(rows, start.size());

  TaskRun run(p);
  run.advance(p.total_steps());
  const Configuration internal = run.integrator().configuration();
  const Configuration labelled = run.integrator().user_configuration();
  ASSERT_NE(run.integrator().order(), identity_order(internal.size()));
  const Configuration fin = read_configuration(file("run.h5.final.txt"));
  EXPECT_EQ(fin.x, labelled.x);
  EXPECT_EQ(fin.y, labelled.y);
  EXPECT_EQ(fin.theta, labelled.theta);
  EXPECT_EQ(fin.R, start.R);  // every label keeps its particle's size
  EXPECT_NE(fin.x, internal.x);
}

// ---- 10. the result file describes itself -------------------------------------------------------

TEST_F(SpheroRun, ResultFileIsSelfDescribing) {
  const TaskParams p = small_params();
  const Outcome o = run_task(task_args(p) + Args{"-series_every", "2"}, "r");
  ASSERT_EQ(o.code, kExitOk) << o.out;
  const std::string path = file("r.h5");
  // A run this short (40 samples) has no converged error: the done line says which and how long
  // a run would do (the largest strain_needed, plus the transient for -strain).
  EXPECT_TRUE(contains(o.out, "sphero-run: errors not converged for ")) << o.out;
  EXPECT_TRUE(contains(o.out, "they need a sampled strain of ")) << o.out;
  EXPECT_TRUE(contains(o.out, ": run with -strain ")) << o.out;

  EXPECT_EQ(read_result_string_attribute(path, "/", "format"), "sphero-task-result");
  EXPECT_EQ(read_result_attributes(path, "/").at("format_version")[0], 2);
  for (const char* a : {"code_version", "version", "compiler", "build_type", "build_flags", "isa"})
    EXPECT_FALSE(read_result_string_attribute(path, "/", a).empty()) << a;
  const Provenance prov = provenance();
  EXPECT_EQ(read_result_string_attribute(path, "/", "code_version"), prov.code_version);
  EXPECT_EQ(read_result_string_attribute(path, "/", "compiler"), prov.compiler);
  EXPECT_EQ(read_result_string_attribute(path, "/", "build_flags"), prov.build_flags);
  EXPECT_EQ(read_result_string_attribute(path, "/", "isa"), prov.isa);
  const std::string units = read_result_string_attribute(path, "/", "units");
  EXPECT_TRUE(contains(units, "length") && contains(units, "time") && contains(units, "energy"))
      << units;

  // Every option, with the value it had.
  const ArrayMap params = read_result_attributes(path, "parameters");
  for (const auto& [k, v] : p.to_map()) {
    ASSERT_EQ(params.count(k), 1u) << k;
    EXPECT_EQ(params.at(k), v) << k;
  }
  EXPECT_EQ(params.size(), p.to_map().size());

  const ArrayMap run = read_result_attributes(path, "run");
  for (const char* k : {"steps", "strain", "samples", "list_builds", "relax_steps",
                        "relax_min_r_over_d", "relax_reached", "wall_seconds", "series_every"}) {
    ASSERT_EQ(run.count(k), 1u) << k;
    EXPECT_TRUE(std::isfinite(run.at(k)[0])) << k;
  }
  EXPECT_EQ(run.at("steps")[0], double(p.total_steps()));
  EXPECT_NEAR(run.at("strain")[0], p.strain, 1e-9);
  EXPECT_EQ(run.at("samples")[0], 40);
  EXPECT_GT(run.at("list_builds")[0], 0);
  EXPECT_GE(run.at("wall_seconds")[0], 0);
  EXPECT_EQ(run.at("series_every")[0], 2);
  EXPECT_EQ(read_result_string_attribute(path, "run", "status"), "finished");

  // The series: every column, every second sample; the statistics use all 40.
  const ArrayMap series = read_result_group(path, "series");
  for (const std::string& col : Sampler::columns()) {
    ASSERT_EQ(series.count(col), 1u) << col;
    EXPECT_EQ(series.at(col).size(), 20u) << col;
  }

  const std::vector<std::string> names = average_names(path);
  const ArrayMap av = read_result_group(path, "averages");
  for (const char* col : {"value", "error", "converged", "samples", "block_size", "tau_int",
                          "tau_int_error", "n_eff", "strain_needed"}) {
    ASSERT_EQ(av.count(col), 1u) << col;
    ASSERT_EQ(av.at(col).size(), names.size()) << col;
  }
  for (const char* k : {"p", "sigma", "sigma_xy", "theta_minus", "mu", "eta", "N1", "p_el", "p_dis",
                        "mean/z", "mean/energy", "mean/z_pairs"}) {
    const auto it = std::find(names.begin(), names.end(), k);
    ASSERT_NE(it, names.end()) << k;
    const std::size_t i = std::size_t(it - names.begin());
    EXPECT_TRUE(std::isfinite(av.at("value")[i])) << k;
    EXPECT_TRUE(std::isfinite(av.at("error")[i]) && av.at("error")[i] >= 0) << k;
    EXPECT_TRUE(av.at("converged")[i] == 0 || av.at("converged")[i] == 1) << k;
    EXPECT_EQ(av.at("samples")[i], 40) << k;
  }

  // A mean of every series column but the strain and the per-sample director (angles are not
  // averaged: theta2 is the director of the averaged order tensor).
  for (const std::string& col : Sampler::columns()) {
    if (col != "strain" && col != "theta2") {
      EXPECT_NE(std::find(names.begin(), names.end(), "mean/" + col), names.end()) << col;
    }
  }
  EXPECT_NE(std::find(names.begin(), names.end(), "theta2"), names.end());
  EXPECT_EQ(std::find(names.begin(), names.end(), "mean/theta2"), names.end());

  // The contact histograms, with their bin edges.
  const ArrayMap m = read_result_group(path, "measurements/contacts");
  for (const char* k : {"P_all", "P_all_error", "P_nr", "vartheta_edges", "arc_edges", "P_theta",
                        "theta_edges", "C_all", "type_fractions", "z_mean"})
    EXPECT_EQ(m.count(k), 1u) << k;
  ASSERT_EQ(
      m.count("P_all") + m.count("vartheta_edges") + m.count("P_theta") + m.count("theta_edges"),
      4u);
  EXPECT_FALSE(m.at("P_all").empty());
  EXPECT_EQ(m.at("P_all_error").size(), m.at("P_all").size());
  EXPECT_EQ(m.at("vartheta_edges").size(), m.at("P_all").size() + 1);
  EXPECT_EQ(m.at("P_theta").size(), std::size_t(p.theta_bins));
  EXPECT_EQ(m.at("theta_edges").size(), std::size_t(p.theta_bins + 1));
  for (const double e : m.at("vartheta_edges")) EXPECT_TRUE(std::isfinite(e));
}

// ---- 11. the smallest task ----------------------------------------------------------------------

// Two samples, the fewest that give an error bar: the task finishes and writes everything.
TEST_F(SpheroRun, ATaskOfTwoSamplesFinishes) {
  TaskParams p = small_params();
  p.transient = 0.5;
  p.sample_every = 0.25;  // samples at steps 2500 and 3750 of 5000
  ASSERT_EQ(p.sample_count(), 2);
  const Outcome o = run_task(task_args(p), "two");
  ASSERT_EQ(o.code, kExitOk) << o.out;
  EXPECT_EQ(read_result_attributes(file("two.h5"), "run").at("samples")[0], 2);
  EXPECT_TRUE(fs::exists(file("two.h5.final.txt")));
  const std::vector<std::string> names = average_names(file("two.h5"));
  EXPECT_NE(std::find(names.begin(), names.end(), "p"), names.end());
}

// ---- 12. a write that fails after work was done
// ---------------------------------------------------

// A file-size limit (ulimit -f; a full disk acts alike) makes the next checkpoint fail: exit 74,
// the message names the file and the cause, the previous checkpoint is untouched, no temporary
// file is left, and once the limit is gone the task continues and ends bit for bit as a straight
// run does.
TEST_F(SpheroRun, AFailedWriteExits74AndLosesNothing) {
  const Args args = task_args(small_params());
  Proc straight = start_task(args, "straight");
  const Outcome first = run_task(args + Args{"-stop_after_steps", "1500"}, "split", "_0");
  ASSERT_EQ(first.code, kExitInterrupted) << first.out;
  const std::string chk = file("split.h5.chk");
  const std::string saved = slurp(chk);
  ASSERT_GT(saved.size(), 4096u);
  Child limited;
  limited.file_size_limit = 4096;
  const Outcome full = run_task(args + Args{"-stop_after_steps", "1500"}, "split", "_1", limited);
  EXPECT_EQ(full.code, kExitIoError) << full.out;
  EXPECT_TRUE(contains(full.out, "checkpoint '" + chk + "'")) << full.out;
  EXPECT_TRUE(contains(full.out, std::strerror(EFBIG))) << full.out;
  EXPECT_TRUE(contains(full.out, "the last checkpoint stays")) << full.out;
  EXPECT_EQ(slurp(chk), saved) << "the failed write touched the checkpoint";
  EXPECT_FALSE(fs::exists(chk + ".tmp"));
  EXPECT_FALSE(fs::exists(file("split.h5")));
  const Outcome last = run_task(args, "split", "_2");
  ASSERT_EQ(last.code, kExitOk) << last.out;
  EXPECT_TRUE(contains(last.out, "continuing from " + chk + " at step 1500")) << last.out;
  const Outcome s = finish(straight);
  ASSERT_EQ(s.code, kExitOk) << s.out;
  expect_same_results(file("straight.h5"), file("split.h5"));
}

// ---- 13. a checkpoint of another build
// ------------------------------------------------------------

// The bit-for-bit promise holds within one build: a checkpoint written by another one (here the
// same state with another instruction set recorded) is refused naming both builds, and continued
// only with -accept_other_build, which the result records.
TEST_F(SpheroRun, ACheckpointOfAnotherBuildIsRefusedUnlessAccepted) {
  const TaskParams p = small_params();
  const Args args = task_args(p);
  Proc straight = start_task(args, "straight");
  const Outcome first = run_task(args + Args{"-stop_after_steps", "1500"}, "split", "_0");
  ASSERT_EQ(first.code, kExitInterrupted) << first.out;
  const std::string chk = file("split.h5.chk");
  Checkpoint ck = read_checkpoint(chk);
  Provenance other = ck.provenance;
  other.isa = "x86-64 elsewhere";
  write_checkpoint(chk, ck.params, ck.state, other);
  const std::string saved = slurp(chk);

  const Outcome refused = run_task(args, "split", "_1");
  EXPECT_EQ(refused.code, kExitBadInput) << refused.out;
  for (const std::string& said :
       {"checkpoint '" + chk + "': written by another build",
        "isa 'x86-64 elsewhere' vs '" + provenance().isa + "'", std::string("-accept_other_build")})
    EXPECT_TRUE(contains(refused.out, said)) << said << "\n" << refused.out;
  EXPECT_EQ(slurp(chk), saved);
  EXPECT_FALSE(fs::exists(file("split.h5")));

  const Outcome accepted = run_task(args + Args{"-accept_other_build"}, "split", "_2");
  ASSERT_EQ(accepted.code, kExitOk) << accepted.out;
  EXPECT_TRUE(contains(accepted.out, "warning: checkpoint '" + chk +
                                         "': continuing a checkpoint "
                                         "of another build"))
      << accepted.out;
  EXPECT_TRUE(contains(read_result_string_attribute(file("split.h5"), "run", "earlier_builds"),
                       "isa x86-64 elsewhere"));
  EXPECT_TRUE(contains(read_checkpoint(chk).earlier_builds, "isa x86-64 elsewhere"));
  const Outcome s = finish(straight);
  ASSERT_EQ(s.code, kExitOk) << s.out;
  // Really the same build here, so the bits agree.
  expect_same_results(file("straight.h5"), file("split.h5"));
}

// ---- 14. stop signals outside the shearing loop
// ---------------------------------------------------

// A signal during the start-up relaxation stops it at once (exit 75, nothing to save); the next
// start redoes the relaxation, which is deterministic, and ends as a straight run does.
TEST_F(SpheroRun, SigtermDuringTheStartupRelaxationStopsAndTheRestartIsExact) {
  TaskParams p = small_params();
  p.N = 256;
  p.phi = 0.9;
  p.strain = 0.5;
  p.transient = 0.1;
  const Args args = task_args(p) + Args{"-relax_max_motion", "3e-5"};  // ~40000 relaxation steps
  Proc straight = start_task(args, "straight");
  Proc run = start_task(args, "split", "_0");
  wait_for(run, "placing 256 particles");
  ASSERT_EQ(::kill(run.pid, SIGTERM), 0);
  const Outcome o = finish(run);
  ASSERT_EQ(o.code, kExitInterrupted) << o.out;
  EXPECT_TRUE(contains(
      o.out, "signal " + std::to_string(SIGTERM) + ": stopped during the start-up relaxation"))
      << o.out;
  EXPECT_FALSE(contains(o.out, "start-up relaxation 1")) << "the relaxation ran to its end";
  EXPECT_FALSE(fs::exists(file("split.h5.chk")));
  const Outcome again = run_task(args, "split", "_1");
  ASSERT_EQ(again.code, kExitOk) << again.out;
  const Outcome s = finish(straight);
  ASSERT_EQ(s.code, kExitOk) << s.out;
  expect_same_results(file("straight.h5"), file("split.h5"));
}

// A stop signal that arrives before the program could install its handler (here: blocked in the
// child, so it is pending when the program starts) still ends in exit 75, not in a killed task.
TEST_F(SpheroRun, ASignalPendingAtStartEndsInExit75) {
  Child blocked;
  blocked.stop_signals_blocked = true;
  Proc p = start_task(task_args(small_params()), "early", "", blocked);
  ASSERT_EQ(::kill(p.pid, SIGTERM), 0);
  const Outcome o = finish(p);
  EXPECT_EQ(o.code, kExitInterrupted) << o.out;
  EXPECT_TRUE(contains(o.out, "stopped before the task started; nothing to save")) << o.out;
  EXPECT_EQ(non_log_files(), std::vector<std::string>{});
}

// ---- 15. one task, one rank ---------------------------------------------------------------------

TEST_F(SpheroRun, MoreThanOneRankIsRefusedPointingToTheSweepDriver) {
  Child mpi;
  mpi.launcher = SPHERO_MPIEXEC;
  mpi.launcher_args = {"-n", "2", "--oversubscribe"};
  const Outcome o = run_task(task_args(small_params()), "mpi", "", mpi);
  EXPECT_NE(o.code, kExitOk) << o.out;
  EXPECT_TRUE(contains(o.out, "sphero-run runs one task on one rank")) << o.out;
  EXPECT_TRUE(contains(o.out, "use sphero-sweep")) << o.out;
  EXPECT_FALSE(fs::exists(file("mpi.h5.chk")));
}

}  // namespace
}  // namespace sphero
