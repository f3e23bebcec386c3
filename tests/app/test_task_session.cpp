// The task session in process, as a sweep worker drives it: each typed outcome (finished,
// interrupted at a chunk, in the start-up relaxation and between the final writes, failed,
// refused, I/O failure), what each leaves on disk, and that every way of splitting a task ends in
// the bits of a straight session.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>

#include "small_task.hpp"
#include "sphero/app/task_session.hpp"
#include "sphero/io/checkpoint.hpp"
#include "sphero/io/result_file.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

namespace fs = std::filesystem;
using test::expect_bits;
using test::slurp;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TaskParams small_params() {
  return test::small_task();
}

// Stops once the run has reached `at` steps, or (at < 0) once its finished state is checkpointed.
// Seen through the progress event that follows the session's look at the stop request, so the stop
// comes at the chunk after the one that reached `at`.
class StopAt : public SessionEvents {
 public:
  explicit StopAt(long long at) : at_(at) {}
  void progress(const TaskRun& run, long long, double) override { look(run); }
  void checkpointed(const TaskRun& run) override { look(run); }
  StopCheck check() {
    return [this] { return stop_ ? std::string("test stop") : std::string(); };
  }

 private:
  void look(const TaskRun& run) {
    if (at_ >= 0 ? run.integrator().steps() >= at_ : run.finished()) stop_ = true;
  }
  long long at_;
  bool stop_ = false;
};

void expect_same_output(const TaskOutput& a, const TaskOutput& b) {
  ASSERT_EQ(a.series.names(), b.series.names());
  for (const std::string& n : a.series.names())
    expect_bits(a.series.column(n), b.series.column(n), "series " + n);
  ASSERT_EQ(a.summary.size(), b.summary.size());
  for (const auto& [k, e] : a.summary)
    expect_bits({e.value, e.error}, {b.summary.at(k).value, b.summary.at(k).error}, k);
  ASSERT_EQ(a.measurements.size(), b.measurements.size());
  for (const auto& [k, v] : a.measurements) expect_bits(v, b.measurements.at(k), k);
  expect_bits(a.final_config.x, b.final_config.x, "final x");
  expect_bits(a.final_config.theta, b.final_config.theta, "final theta");
  EXPECT_EQ(a.info.steps, b.info.steps);
  EXPECT_EQ(a.info.list_builds, b.info.list_builds);
}

class Session : public test::TempDirTest {
 protected:
  SessionOptions quick() const {
    SessionOptions o;
    o.progress_every = 0;  // an event at every chunk
    return o;
  }
  SessionResult run(const std::string& name, const StopCheck& stop = {},
                    SessionEvents* ev = nullptr, const TaskParams& p = small_params(),
                    const Provenance& build = provenance(), bool accept = false) {
    SessionOptions o = quick();
    o.accept_other_build = accept;
    return TaskSession(p, TaskFiles::next_to(file(name + ".h5")), o, build).run(stop, ev);
  }
  TaskOutput straight() {
    SessionResult r = run("straight");
    EXPECT_EQ(r.status, SessionStatus::Finished) << r.message;
    return r.output ? *r.output : TaskOutput{};
  }
};

TEST_F(Session, AFinishedSessionReturnsWhatItsResultFileHolds) {
  const SessionResult r = run("a");
  ASSERT_EQ(r.status, SessionStatus::Finished) << r.message;
  ASSERT_TRUE(r.output);
  EXPECT_FALSE(r.resumed);
  EXPECT_EQ(r.steps, small_params().total_steps());
  EXPECT_EQ(r.steps_run, r.steps);
  const std::string path = file("a.h5");
  const ArrayMap series = read_result_group(path, "series");
  for (const std::string& n : r.output->series.names())
    expect_bits(series.at(n), r.output->series.column(n), n);
  EXPECT_TRUE(fs::exists(path + ".final.txt"));
  const Checkpoint ck = read_checkpoint(path + ".chk");
  EXPECT_EQ(ck.state.dyn.step, r.steps) << "the finished state is checkpointed";
}

TEST_F(Session, AStopAtAChunkCheckpointsAndTheNextSessionEndsAsAStraightOne) {
  const TaskOutput ref = straight();
  StopAt stop(1000);
  const SessionResult a = run("split", stop.check(), &stop);
  ASSERT_EQ(a.status, SessionStatus::Interrupted) << a.message;
  EXPECT_TRUE(contains(a.message, "test stop: checkpoint written to " + file("split.h5.chk")))
      << a.message;
  EXPECT_EQ(a.steps, 1200);  // chunks of 200: reached 1000, stopped at the next boundary
  EXPECT_FALSE(fs::exists(file("split.h5")));
  const SessionResult b = run("split");
  ASSERT_EQ(b.status, SessionStatus::Finished) << b.message;
  EXPECT_TRUE(b.resumed);
  EXPECT_EQ(b.steps_run, small_params().total_steps() - 1200);
  expect_same_output(ref, *b.output);
}

TEST_F(Session, AStopInTheStartupRelaxationSavesNothingAndTheRestartIsExact) {
  const TaskOutput ref = straight();
  int asked = 0;
  // Not yet when the session starts, then at the relaxation's first look.
  const StopCheck stop = [&] { return ++asked > 1 ? std::string("test stop") : std::string(); };
  const SessionResult a = run("split", stop);
  ASSERT_EQ(a.status, SessionStatus::Interrupted) << a.message;
  EXPECT_TRUE(contains(a.message, "test stop: stopped during the start-up relaxation"))
      << a.message;
  EXPECT_EQ(asked, 2);
  EXPECT_FALSE(fs::exists(file("split.h5.chk")));
  const SessionResult b = run("split");
  ASSERT_EQ(b.status, SessionStatus::Finished) << b.message;
  EXPECT_FALSE(b.resumed);
  expect_same_output(ref, *b.output);
}

TEST_F(Session, AStopBetweenTheFinalWritesIsActedOnAndTheRestIsWrittenWithoutStepping) {
  const TaskOutput ref = straight();
  StopAt stop(-1);  // once the finished state is checkpointed
  const SessionResult a = run("split", stop.check(), &stop);
  ASSERT_EQ(a.status, SessionStatus::Interrupted) << a.message;
  EXPECT_TRUE(contains(a.message, "before writing the result")) << a.message;
  EXPECT_FALSE(fs::exists(file("split.h5")));
  EXPECT_EQ(read_checkpoint(file("split.h5.chk")).state.dyn.step, small_params().total_steps());
  const SessionResult b = run("split");
  ASSERT_EQ(b.status, SessionStatus::Finished) << b.message;
  EXPECT_TRUE(b.resumed);
  EXPECT_EQ(b.steps_run, 0);
  expect_same_output(ref, *b.output);
  EXPECT_TRUE(fs::exists(file("split.h5")));
}

TEST_F(Session, ACheckpointOfAnotherBuildIsRefusedNamingBothAndAcceptedOnRequest) {
  const TaskOutput ref = straight();
  StopAt stop(1000);
  ASSERT_EQ(run("split", stop.check(), &stop).status, SessionStatus::Interrupted);
  const std::string chk = file("split.h5.chk"), saved = slurp(chk);
  Provenance other = provenance();
  other.build_flags += " -funroll-loops";
  const SessionResult refused = run("split", {}, nullptr, small_params(), other);
  ASSERT_EQ(refused.status, SessionStatus::Refused);
  EXPECT_TRUE(contains(refused.message, "written by another build: it was written by " +
                                            describe_build(provenance()) + ", this is " +
                                            describe_build(other)))
      << refused.message;
  EXPECT_TRUE(contains(refused.message, "build_flags '")) << refused.message;
  EXPECT_EQ(slurp(chk), saved);
  const SessionResult accepted = run("split", {}, nullptr, small_params(), other, true);
  ASSERT_EQ(accepted.status, SessionStatus::Finished) << accepted.message;
  EXPECT_EQ(accepted.output->info.earlier_builds, describe_build(provenance()));
  expect_same_output(ref, *accepted.output);  // the same code really, so the same bits
}

TEST_F(Session, OtherModelOptionsAndUnwritableFoldersAreRefusedBeforeAnyWork) {
  StopAt stop(1000);
  ASSERT_EQ(run("split", stop.check(), &stop).status, SessionStatus::Interrupted);
  const std::string saved = slurp(file("split.h5.chk"));
  TaskParams other = small_params();
  other.phi = 0.81;
  const SessionResult r = run("split", {}, nullptr, other);
  ASSERT_EQ(r.status, SessionStatus::Refused);
  EXPECT_TRUE(contains(r.message, "-phi is 0.81 but the saved run has 0.8")) << r.message;
  EXPECT_EQ(slurp(file("split.h5.chk")), saved);

  const SessionResult nowhere = run("missing/task");
  ASSERT_EQ(nowhere.status, SessionStatus::Refused);
  EXPECT_TRUE(contains(nowhere.message, "the folder '" + file("missing") + "' does not exist"))
      << nowhere.message;
  EXPECT_EQ(nowhere.steps, 0);
}

// A saved state that cannot be stepped (a non-finite coordinate) fails the task with the error
// of the integrator, naming the particle by its label; the checkpoint stays as it was.
TEST_F(Session, AStateThatCannotBeSteppedFailsTheTaskAndKeepsTheCheckpoint) {
  StopAt stop(1000);
  ASSERT_EQ(run("split", stop.check(), &stop).status, SessionStatus::Interrupted);
  const std::string chk = file("split.h5.chk");
  Checkpoint ck = read_checkpoint(chk);
  ck.state.dyn.config.x[17] = std::numeric_limits<double>::quiet_NaN();
  write_checkpoint(chk, ck.params, ck.state, ck.provenance);
  const std::string saved = slurp(chk);
  const SessionResult r = run("split");
  ASSERT_EQ(r.status, SessionStatus::Failed) << r.message;
  EXPECT_TRUE(contains(r.message, "run stopped: ")) << r.message;
  EXPECT_TRUE(contains(r.message, "non-finite")) << r.message;
  // Internal index 17 of the state is the user's particle order[17], and named so.
  EXPECT_TRUE(contains(r.message, "particle " + std::to_string(ck.state.dyn.order[17]) + " "))
      << r.message;
  EXPECT_EQ(slurp(chk), saved);
  EXPECT_FALSE(fs::exists(file("split.h5")));
}

// A file-size limit (as a full disk) makes the first checkpoint fail: an I/O failure naming the
// file, with no temporary file left behind.
TEST_F(Session, AWriteThatFailsIsAnIoFailure) {
  std::signal(SIGXFSZ, SIG_IGN);
  struct rlimit old {};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  struct rlimit small = old;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  StopAt stop(1000);
  const SessionResult r = run("full", stop.check(), &stop);
  ::setrlimit(RLIMIT_FSIZE, &old);
  ASSERT_EQ(r.status, SessionStatus::IoFailure) << r.message;
  EXPECT_TRUE(contains(r.message, "checkpoint '" + file("full.h5.chk") + "'")) << r.message;
  EXPECT_TRUE(contains(r.message, std::strerror(EFBIG))) << r.message;
  EXPECT_FALSE(fs::exists(file("full.h5.chk")));
  EXPECT_FALSE(fs::exists(file("full.h5.chk.tmp")));
  EXPECT_EQ(r.steps, 1200);
}

}  // namespace
}  // namespace sphero
