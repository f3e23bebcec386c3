// End-to-end tests of sphero-sweep under the mpiexec CMake found: sweeps on 1, 2, 3, 5 ranks give
// the same archive, whose every task equals sphero-run's; a job SIGKILLed at random moments and
// restarted, or stopped by a signal on one rank and restarted on another rank count, ends bit for
// bit as a straight run; and the faults: a damaged checkpoint, a task that cannot run, a full
// disk, a restart with other options, bad options and files, a rank that dies. Extending a
// finished sweep leaves its finished tasks untouched.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "processes.hpp"
#include "rng.hpp"
#include "sphero/app/sweep_program.hpp"
#include "sphero/io/archive.hpp"
#include "sphero/io/checkpoint.hpp"
#include "sphero/io/result_file.hpp"
#include "sphero/sweep/task_cost.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

namespace fs = std::filesystem;
using test::Args;
using test::Child;
using test::expect_bits;
using test::Outcome;
using test::Proc;
using test::slurp;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}
Args operator+(Args a, const Args& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

// Four tasks of 5000 and 10000 steps at N = 64.
Args small_sweep() {
  return {"-N",
          "64",
          "-alpha",
          "0,1",
          "-phi",
          "0.8",
          "-gdot",
          "1e-2,5e-3",
          "-strain",
          "1",
          "-transient",
          "0.2",
          "-sample_every",
          "0.02",
          "-block_samples",
          "8",
          "-progress_every",
          "1"};  // clang-format: one option and its value a pair
}
// Four tasks of 100000 steps (about a second each) at N = 256, checkpointed every 0.2 s: long
// enough to be caught by kills and stops.
Args long_sweep() {
  return {"-N",
          "256",
          "-alpha",
          "0,1",
          "-phi",
          "0.8,0.84",
          "-gdot",
          "3e-3",
          "-strain",
          "6",
          "-transient",
          "0.5",
          "-sample_every",
          "0.05",
          "-block_samples",
          "8",
          "-checkpoint_every",
          "0.2",
          "-progress_every",
          "1"};
}

// The datasets of two archives agree bit for bit, the fields of the wall clock and of the
// attempts aside.
void expect_same_archives(const std::string& a, const std::string& b) {
  const auto x = read_archive_numbers(a), y = read_archive_numbers(b);
  ASSERT_EQ(x.size(), y.size());
  std::size_t compared = 0;
  for (const auto& [k, v] : x) {
    if (k == "tasks/wall_seconds" || k == "tasks/ns_per_particle_step" || k == "tasks/updated" ||
        k == "tasks/attempts" || k == "tasks/message")
      continue;
    ASSERT_EQ(y.count(k), 1u) << k;
    expect_bits(v, y.at(k), k);
    ++compared;
  }
  EXPECT_GT(compared, 90u);
}

// Two task result files (and their final configurations) agree bit for bit.
void expect_same_task(const std::string& a, const std::string& b) {
  const TaskResult x = read_task_result(a, a + ".final.txt"),
                   y = read_task_result(b, b + ".final.txt");
  ASSERT_EQ(x.output.series.names(), y.output.series.names());
  ASSERT_GT(x.output.series.rows(), 0u);
  for (const std::string& n : x.output.series.names())
    expect_bits(x.output.series.column(n), y.output.series.column(n), n);
  ASSERT_EQ(x.output.summary.size(), y.output.summary.size());
  for (const auto& [k, e] : x.output.summary)
    expect_bits({e.value, e.error}, {y.output.summary.at(k).value, y.output.summary.at(k).error},
                k);
  for (const auto& [k, v] : x.output.measurements) expect_bits(v, y.output.measurements.at(k), k);
  expect_bits(x.output.final_config.x, y.output.final_config.x, "final x");
  expect_bits(x.output.final_config.theta, y.output.final_config.theta, "final theta");
  EXPECT_EQ(x.output.info.steps, y.output.info.steps);
  EXPECT_EQ(x.output.info.list_builds, y.output.info.list_builds);
}

std::size_t finished_tasks(const std::string& archive) {
  const ArchiveHeader h = read_archive_header(archive);
  return std::size_t(std::count_if(h.tasks.begin(), h.tasks.end(), [](const ArchiveTask& t) {
    return t.state == TaskState::Finished;
  }));
}

// The PIDs of the children of `pid` (the ranks mpiexec started).
std::vector<pid_t> children_of(pid_t pid) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc/" + std::to_string(pid) + "/task")) {
    std::ifstream in(e.path() / "children");
    for (pid_t c; in >> c;) out.push_back(c);
  }
  return out;
}

class SpheroSweep : public test::TempDirTest {
 protected:
  void SetUp() override {
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
    ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
    // A rank started without mpiexec runs as a singleton without a daemon of its own.
    ::setenv("OMPI_MCA_ess_singleton_isolated", "1", 1);
    TempDirTest::SetUp();
  }
  // sphero-sweep with `args` on `ranks` ranks (0: started without mpiexec, one rank), writing
  // <name>.h5 in the test's folder, its log <name><tag>.log.
  Proc start_sweep(const Args& args, const std::string& name, int ranks,
                   const std::string& tag = "", Child child = {}) {
    if (ranks > 0 && child.launcher.empty()) {
      child.launcher = SPHERO_MPIEXEC;
      child.launcher_args = {"-n", std::to_string(ranks), "--oversubscribe"};
    }
    return test::start_program(SPHERO_SWEEP_EXE, args + Args{"-output", file(name + ".h5")}, dir_,
                               file(name + tag + ".log"), child);
  }
  Outcome run_sweep(const Args& args, const std::string& name, int ranks,
                    const std::string& tag = "", Child child = {}) {
    Proc p = start_sweep(args, name, ranks, tag, child);
    return test::finish(p, 300);
  }
  void wait_for(const Proc& p, const std::string& text) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (!contains(slurp(p.log), text)) {
      ASSERT_LT(std::chrono::steady_clock::now(), deadline) << slurp(p.log);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  std::string task(const std::string& name, const std::string& key) const {
    return task_result_path(file(name + ".h5.tasks"), key);
  }
};

// ---- 1. the same sweep on 1, 2, 3 and 5 ranks, and each task as sphero-run runs it
// --------------------

TEST_F(SpheroSweep, OneTwoThreeAndFiveRanksGiveOneArchiveWhoseTasksAreThoseOfSpheroRun) {
  Proc two = start_sweep(small_sweep(), "two", 2);
  Proc three = start_sweep(small_sweep(), "three", 3);
  Proc five = start_sweep(small_sweep(), "five", 5);
  Proc one = start_sweep(small_sweep(), "one", 0);
  const Args one_task = {"-N",         "64",      "-alpha",        "1",       "-phi",
                         "0.8",        "-gdot",   "5e-3",          "-strain", "1",
                         "-transient", "0.2",     "-sample_every", "0.02",    "-block_samples",
                         "8",          "-output", file("alone.h5")};
  Proc alone = test::start_program(SPHERO_RUN_EXE, one_task, dir_, file("alone.log"));
  for (Proc* p : {&two, &three, &five, &one}) {
    const Outcome o = test::finish(*p, 300);
    ASSERT_EQ(o.code, kSweepOk) << o.out;
    EXPECT_TRUE(contains(o.out, "done: all 4 tasks finished")) << o.out;
    EXPECT_TRUE(contains(o.out, "master (rank 0) used")) << o.out;
  }
  ASSERT_EQ(test::finish(alone).code, 0);
  EXPECT_EQ(finished_tasks(file("two.h5")), 4u);
  expect_same_archives(file("two.h5"), file("three.h5"));
  expect_same_archives(file("two.h5"), file("one.h5"));
  expect_same_archives(file("two.h5"), file("five.h5"));
  expect_same_task(file("alone.h5"), task("three", "a1_p0.8_g0.005_s1"));

  // Readable without our code: h5py sees the format, the keys and the states.
  const std::string script =
      "import h5py\n"
      "f = h5py.File('" +
      file("three.h5") +
      "', 'r')\n"
      "print(f.attrs['format'].decode(), f.attrs['code_version'].decode())\n"
      "print(sorted(k.decode() for k in f['tasks/key'][:]))\n"
      "print(list(f['tasks/status'][:]), f['averages/value'].shape)\n";
  test::spit(file("read.py"), script);
  const Outcome py = [&] {
    Proc p = test::start_program(SPHERO_PYTHON, {file("read.py")}, dir_, file("py.log"));
    return test::finish(p);
  }();
  ASSERT_EQ(py.code, 0) << py.out;
  EXPECT_TRUE(contains(py.out, "sphero-sweep-archive " + provenance().code_version)) << py.out;
  EXPECT_TRUE(contains(py.out, "'a0_p0.8_g0.01_s1'")) << py.out;
  EXPECT_TRUE(contains(py.out, "[3, 3, 3, 3]")) << py.out;
}

// ---- 2. kills and stops
// -----------------------------------------------------------------------------

// SIGKILL of the whole job (mpiexec and every rank) at random moments, three times, then runs to
// the end: every dataset equals that of a straight run.
TEST_F(SpheroSweep, AJobKilledAtRandomMomentsAndRestartedEndsBitForBitAsAStraightRun) {
  Proc straight = start_sweep(long_sweep(), "straight", 2);
  test::Rng rng(20261216);
  int kills = 0;
  for (int k = 0; k < 3; ++k) {
    Proc p = start_sweep(long_sweep(), "killed", 3, "_" + std::to_string(k));
    wait_for(p, "to run on");
    std::this_thread::sleep_for(std::chrono::duration<double>(rng.uniform(0.2, 1.2)));
    test::kill_group(p, SIGKILL);
    const Outcome o = test::finish(p);
    if (o.code == 128 + SIGKILL) ++kills;
  }
  EXPECT_GE(kills, 2) << "the job ended before it was killed";
  const Outcome last = run_sweep(long_sweep(), "killed", 3, "_last");
  ASSERT_EQ(last.code, kSweepOk) << last.out;
  const Outcome s = test::finish(straight, 300);
  ASSERT_EQ(s.code, kSweepOk) << s.out;
  expect_same_archives(file("straight.h5"), file("killed.h5"));
  for (const ArchiveTask& t : read_archive_header(file("straight.h5")).tasks)
    expect_same_task(task("straight", t.key), task("killed", t.key));
}

// A SIGTERM to one rank stops the whole job: every running task checkpoints, every rank exits 75;
// the restart on another rank count ends as a straight run.
TEST_F(SpheroSweep, ASignalOnOneRankStopsTheJobWith75AndARestartOnOtherRanksIsExact) {
  Proc straight = start_sweep(long_sweep(), "straight", 2);
  Proc p = start_sweep(long_sweep(), "split", 3, "_0");
  wait_for(p, "to run on");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const std::vector<pid_t> ranks = children_of(p.pid);
  ASSERT_EQ(ranks.size(), 3u);
  ::kill(ranks.back(), SIGTERM);
  const Outcome o = test::finish(p);
  ASSERT_EQ(o.code, kSweepInterrupted) << o.out;
  EXPECT_TRUE(contains(o.out, "signal 15 on rank")) << o.out;
  EXPECT_TRUE(contains(o.out, "every running task wrote its checkpoint")) << o.out;
  const ArchiveHeader h = read_archive_header(file("split.h5"));
  std::size_t stopped = 0;
  for (const ArchiveTask& t : h.tasks) {
    EXPECT_NE(t.state, TaskState::Running) << t.key;
    if (t.state == TaskState::Stopped) {
      ++stopped;
      EXPECT_EQ(read_checkpoint(task("split", t.key) + ".chk").state.dyn.step, t.steps) << t.key;
    }
  }
  EXPECT_GE(stopped, 1u);
  const Outcome r = run_sweep(long_sweep(), "split", 2, "_1");
  ASSERT_EQ(r.code, kSweepOk) << r.out;
  EXPECT_TRUE(contains(r.out, "to run on 1 worker")) << r.out;
  ASSERT_EQ(test::finish(straight, 300).code, kSweepOk);
  expect_same_archives(file("straight.h5"), file("split.h5"));
}

// -max_hours stops like a signal; a rank that dies takes the job down instead of hanging it.
TEST_F(SpheroSweep, ATimeBudgetStopsWith75AndADeadRankEndsTheJob) {
  const Outcome budget = run_sweep(long_sweep() + Args{"-max_hours", "0.0002"}, "budget", 3);
  EXPECT_EQ(budget.code, kSweepInterrupted) << budget.out;
  EXPECT_TRUE(contains(budget.out, "-max_hours " + to_text(0.0002) + " reached")) << budget.out;

  Proc p = start_sweep(long_sweep(), "dead", 3);
  wait_for(p, "to run on");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::vector<pid_t> ranks = children_of(p.pid);
  ASSERT_EQ(ranks.size(), 3u);
  ::kill(ranks.back(), SIGKILL);
  const Outcome o = test::finish(p, 60);
  EXPECT_NE(o.code, kSweepOk) << o.out;
  EXPECT_NE(o.code, -1) << "the job hung";
}

// ---- 3. faults
// ---------------------------------------------------------------------------------------

// A task whose checkpoint is damaged continues from the previous one (the same bits in the end); a
// task whose checkpoints are both unusable is recorded as failed with its message and the sweep
// goes on (exit 3).
TEST_F(SpheroSweep, ADamagedCheckpointFallsBackAndATaskThatCannotRunIsRecordedAsFailed) {
  Proc straight = start_sweep(long_sweep(), "straight", 2);
  const Outcome first = run_sweep(long_sweep() + Args{"-max_hours", "0.0002"}, "hurt", 3, "_0");
  ASSERT_EQ(first.code, kSweepInterrupted) << first.out;
  std::vector<std::string> with_prev;
  for (const ArchiveTask& t : read_archive_header(file("hurt.h5")).tasks) {
    const std::string chk = task("hurt", t.key) + ".chk";
    if (t.state == TaskState::Stopped && fs::exists(chk + ".prev")) with_prev.push_back(t.key);
  }
  ASSERT_GE(with_prev.size(), 2u) << first.out;
  const std::string fallback = with_prev[0], broken = with_prev[1];
  for (const std::string& f : {task("hurt", fallback) + ".chk", task("hurt", broken) + ".chk",
                               task("hurt", broken) + ".chk.prev"}) {
    std::string d = slurp(f);
    d[d.size() / 2] ^= 0x20;
    test::spit(f, d);
  }
  const Outcome second = run_sweep(long_sweep(), "hurt", 3, "_1");
  EXPECT_EQ(second.code, kSweepSomeFailed) << second.out;
  EXPECT_TRUE(contains(second.out, "task " + fallback + ": warning: checkpoint")) << second.out;
  EXPECT_TRUE(contains(second.out, "task " + broken + " failed: checkpoint")) << second.out;
  EXPECT_TRUE(contains(second.out, "checksum mismatch")) << second.out;
  const ArchiveHeader h = read_archive_header(file("hurt.h5"));
  for (const ArchiveTask& t : h.tasks) {
    if (t.key == broken) {
      EXPECT_EQ(t.state, TaskState::Failed);
      EXPECT_TRUE(contains(t.message, "checksum mismatch")) << t.message;
    } else {
      EXPECT_EQ(t.state, TaskState::Finished) << t.key;
    }
  }
  ASSERT_EQ(test::finish(straight, 300).code, kSweepOk);
  expect_same_task(task("straight", fallback), task("hurt", fallback));
  // Failed tasks stay failed on a restart unless asked for.
  const Outcome again = run_sweep(long_sweep(), "hurt", 2, "_2");
  EXPECT_EQ(again.code, kSweepSomeFailed) << again.out;
  EXPECT_TRUE(contains(again.out, "1 failed before, 0 to run")) << again.out;
}

// A full disk stops the sweep with exit 74, and nothing is lost: the next start continues and
// ends as a straight run. The disk is made full for one task's next checkpoint by putting
// /dev/full (every write: ENOSPC) where the checkpoint's temporary file goes.
TEST_F(SpheroSweep, AFullDiskStopsTheSweepWith74AndLosesNothing) {
  Proc straight = start_sweep(small_sweep(), "straight", 2);
  const Outcome first = run_sweep(small_sweep() + Args{"-max_hours", "1e-9"}, "full", 2, "_0");
  ASSERT_EQ(first.code, kSweepInterrupted) << first.out;
  const std::string chk = task("full", "a1_p0.8_g0.005_s1") + ".chk";
  fs::create_symlink("/dev/full", chk + ".tmp");
  const Outcome full = run_sweep(small_sweep(), "full", 3, "_1");
  EXPECT_EQ(full.code, kSweepIoError) << full.out;
  EXPECT_TRUE(contains(full.out, "a write failed")) << full.out;
  EXPECT_TRUE(contains(full.out, "checkpoint '" + chk + "'")) << full.out;
  EXPECT_TRUE(contains(full.out, std::strerror(ENOSPC))) << full.out;
  EXPECT_FALSE(fs::exists(fs::symlink_status(chk + ".tmp"))) << "the temporary file stayed";
  const Outcome last = run_sweep(small_sweep(), "full", 3, "_2");
  ASSERT_EQ(last.code, kSweepOk) << last.out;
  ASSERT_EQ(test::finish(straight).code, kSweepOk);
  expect_same_archives(file("straight.h5"), file("full.h5"));
}

TEST_F(SpheroSweep, ARestartWithOtherModelOptionsIsRefusedNamingTheOption) {
  ASSERT_EQ(run_sweep(small_sweep(), "s", 2).code, kSweepOk);
  const std::string before = slurp(file("s.h5"));
  const Outcome o = run_sweep(small_sweep() + Args{"-N", "128"}, "s", 2, "_other");
  EXPECT_EQ(o.code, kSweepBadInput) << o.out;
  EXPECT_TRUE(contains(o.out,
                       "refusing to continue with other model options: -N is 128 but the "
                       "archive has 64"))
      << o.out;
  const Outcome st = run_sweep(small_sweep() + Args{"-strain", "2"}, "s", 2, "_strain");
  EXPECT_EQ(st.code, kSweepBadInput) << st.out;
  EXPECT_TRUE(contains(st.out, "has -strain 1 in the archive but 2 in this sweep")) << st.out;
  EXPECT_EQ(slurp(file("s.h5")), before);
}

TEST_F(SpheroSweep, BadOptionsAndFilesAreRefusedBeforeAnyWork) {
  const std::vector<std::pair<Args, std::string>> cases = {
      {{"-options_file", file("missing.opts")}, "missing.opts"},
      {{"-phi", "0.8,,0.9"}, "option -phi item 2"},
      {{"-phi", "0.9:0.8:0.01"}, "below start"},
      {{"-alpha", "1,1"}, "-alpha"},
      {{"-checkpoint_every", "0"}, "option -checkpoint_every 0 is out of range"},
      {{"-archive_series", "-1"}, "option -archive_series -1 is out of range"},
      {{"-phii", "0.8"}, "unknown option -phii"},
      {{"-N", "8"}, "-N 8 is too small"},
  };
  std::vector<Proc> procs;
  for (std::size_t k = 0; k < cases.size(); ++k)
    procs.push_back(start_sweep(small_sweep() + cases[k].first, "bad" + std::to_string(k), 0));
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const Outcome o = test::finish(procs[k]);
    EXPECT_EQ(o.code, kSweepBadInput) << cases[k].first[0] << "\n" << o.out;
    EXPECT_TRUE(contains(o.out, cases[k].second)) << cases[k].second << "\n" << o.out;
    EXPECT_FALSE(fs::exists(file("bad" + std::to_string(k) + ".h5"))) << o.out;
  }
}

// ---- 4. growing a sweep, the dry run, the default sweep
// -----------------------------------------------

TEST_F(SpheroSweep, ExtendingAFinishedSweepAddsTasksWithoutTouchingFinishedOnes) {
  const Args base = {
      "-N",      "64", "-alpha",     "1",   "-phi",          "0.8",  "-gdot",          "1e-2,5e-3",
      "-strain", "1",  "-transient", "0.2", "-sample_every", "0.02", "-block_samples", "8"};
  ASSERT_EQ(run_sweep(base, "grow", 2).code, kSweepOk);
  const auto before = read_archive_numbers(file("grow.h5"));
  const ArchiveHeader h0 = read_archive_header(file("grow.h5"));
  Args more = base;
  more[5] = "0.8,0.82";  // -phi
  const Outcome o = run_sweep(more + Args{"-seed", "1,2"}, "grow", 2, "_more");
  ASSERT_EQ(o.code, kSweepOk) << o.out;
  EXPECT_TRUE(contains(o.out, "8 tasks: 2 finished before")) << o.out;
  EXPECT_TRUE(contains(o.out, "grown by 6 tasks")) << o.out;
  const auto after = read_archive_numbers(file("grow.h5"));
  const ArchiveHeader h1 = read_archive_header(file("grow.h5"));
  ASSERT_EQ(h1.tasks.size(), 8u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(h1.tasks[k].key, h0.tasks[k].key);
    EXPECT_EQ(h1.tasks[k].attempts, h0.tasks[k].attempts);
    EXPECT_EQ(h1.tasks[k].updated, h0.tasks[k].updated) << "a finished task was touched";
  }
  for (const auto& [k, v] : before) {
    const std::vector<double>& w = after.at(k);
    ASSERT_EQ(w.size() * 2, v.size() * 8) << k;
    expect_bits(std::vector<double>(w.begin(), w.begin() + long(v.size())), v, k);
  }
  EXPECT_EQ(finished_tasks(file("grow.h5")), 8u);
}

TEST_F(SpheroSweep, TheDryRunPrintsTheTaskTableAndWritesNothing) {
  const Outcome o =
      // PETSc's own options (-options_view) are PETSc's, not a typo.
      run_sweep(small_sweep() + Args{"-dry_run", "-speed_ns", "40", "-ranks", "5", "-options_view"},
                "dry", 0);
  ASSERT_EQ(o.code, kSweepOk) << o.out;
  for (const char* s : {"a0_p0.8_g0.01_s1", "a1_p0.8_g0.005_s1", "expected wall time", "4 workers",
                        "40.0 ns per particle-step"})
    EXPECT_TRUE(contains(o.out, s)) << s << "\n" << o.out;
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir_))
    if (e.path().extension() != ".log" && e.path().extension() != ".ompi")
      left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{});
}

// The built-in sweep: its tasks are valid and take a few minutes on two cores at this project's
// measured speed (45 ns per particle-step).
TEST(DefaultSweep, IsSmallAndValid) {
  const std::vector<PlannedTask> plan = plan_tasks(default_sweep());
  EXPECT_EQ(plan.size(), 8u);
  double seconds = 0;
  for (const PlannedTask& t : plan) {
    EXPECT_EQ(t.params.N, 256);
    seconds += estimated_seconds(t.params, 45);
  }
  EXPECT_LT(seconds / 2, 240.0);
  EXPECT_GT(seconds / 2, 20.0);
}

}  // namespace
}  // namespace sphero
