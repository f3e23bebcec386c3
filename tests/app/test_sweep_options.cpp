// Reading a sweep's definition from PETSc's options database: lists and ranges, lists far longer
// than any buffer (never cut: an over-long list is refused), -options_file, bad values named,
// -strain_for_gdot, and the model options shared with sphero-run (names, defaults, help texts).
// PETSc is started once per process; each test starts from an empty options database.
#include <gtest/gtest.h>
#include <petscsys.h>

#include <cstdarg>
#include <cstdio>
#include <set>
#include <string>
#include <vector>

#include "sphero/app/petsc_options.hpp"
#include "sphero/app/sweep_options.hpp"
#include "sphero/app/task_options.hpp"
#include "sphero/core/error.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

using test::error_of;

class PetscEnvironment : public ::testing::Environment {
 public:
  void SetUp() override { session_ = new PetscSession(&argc_, &argv_, "test_sweep_options"); }
  void TearDown() override { delete session_; }

 private:
  PetscSession* session_ = nullptr;
  char name_[20] = "test_sweep_options";
  char* args_[2] = {name_, nullptr};
  int argc_ = 1;
  char** argv_ = args_;
};
[[maybe_unused]] ::testing::Environment* const petsc_env =
    ::testing::AddGlobalTestEnvironment(new PetscEnvironment);

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

void set(const char* name, const std::string& value) {
  ASSERT_EQ(PetscOptionsSetValue(nullptr, name, value.c_str()), 0) << name;
}

class SweepOptions : public test::TempDirTest {
 protected:
  void SetUp() override {
    TempDirTest::SetUp();
    ASSERT_EQ(PetscOptionsClear(nullptr), 0);
  }
  void TearDown() override {
    PetscOptionsClear(nullptr);
    TempDirTest::TearDown();
  }
};

std::string seeds_text(std::size_t n) {
  std::string t;
  for (std::size_t k = 1; k <= n; ++k) t += (k > 1 ? "," : "") + std::to_string(k);
  return t;
}

TEST_F(SweepOptions, DefaultsAreOneTaskOfSpheroRunsDefaults) {
  const SweepSpec s = read_sweep_options();
  EXPECT_EQ(s.alpha, std::vector<double>{0.01});
  EXPECT_EQ(s.phi, std::vector<double>{0.845});
  EXPECT_EQ(s.gdot, std::vector<double>{1e-4});
  EXPECT_EQ(s.seed, std::vector<std::uint64_t>{1});
  EXPECT_TRUE(s.strain_for_gdot.empty());
  const std::vector<PlannedTask> t = plan_tasks(s);
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0].params.to_map(), read_task_options().to_map());
}

TEST_F(SweepOptions, ListsAndRanges) {
  set("-alpha", "0,0.5:2:0.5");
  set("-phi", "0.80:0.90:0.01,0.905");
  set("-gdot", "1e-4,4e-5,1e-5");
  set("-seed", "1:8,100");
  set("-N", "64");
  const SweepSpec s = read_sweep_options();
  EXPECT_EQ(s.alpha, (std::vector<double>{0, 0.5, 1, 1.5, 2}));
  ASSERT_EQ(s.phi.size(), 12u);
  EXPECT_EQ(s.phi[10], 0.9);
  EXPECT_EQ(s.phi[11], 0.905);
  EXPECT_EQ(s.gdot, (std::vector<double>{1e-4, 4e-5, 1e-5}));
  EXPECT_EQ(s.seed, (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6, 7, 8, 100}));
  EXPECT_EQ(s.base.N, 64);
  EXPECT_EQ(plan_tasks(s).size(), 5u * 12 * 3 * 9);
  EXPECT_NO_THROW(refuse_unused_options());  // every list counts as read
}

TEST_F(SweepOptions, FromAnOptionsFile) {
  const std::string path = file("sweep.opts");
  test::spit(path,
             "# a sweep\n-alpha 1,4\n-phi 0.80:0.90:0.05\n-gdot 1e-5\n-seed 3:5\n"
             "-strain_for_gdot 1e-5:60\n-N 128\n");
  ASSERT_EQ(PetscOptionsInsertFile(PETSC_COMM_WORLD, nullptr, path.c_str(), PETSC_TRUE), 0);
  const SweepSpec s = read_sweep_options();
  EXPECT_EQ(s.alpha, (std::vector<double>{1, 4}));
  EXPECT_EQ(s.phi, (std::vector<double>{0.8, 0.85, 0.9}));
  EXPECT_EQ(s.seed, (std::vector<std::uint64_t>{3, 4, 5}));
  ASSERT_EQ(s.strain_for_gdot.size(), 1u);
  EXPECT_EQ(s.strain_for_gdot[0].strain, 60);
  EXPECT_EQ(s.base.N, 128);
}

TEST_F(SweepOptions, ListsOfThousandsOfEntriesAreReadWhole) {
  // 0.5000, 0.5001, ..., 0.9999 written out: 5000 values, about 35 kB of text.
  std::string phi;
  for (int k = 0; k < 5000; ++k) {
    char item[16];
    std::snprintf(item, sizeof item, "%s0.%04d", k ? "," : "", 5000 + k);
    phi += item;
  }
  set("-phi", phi);
  SweepSpec s = read_sweep_options();
  ASSERT_EQ(s.phi.size(), 5000u);
  EXPECT_EQ(s.phi.front(), 0.5);
  EXPECT_EQ(s.phi.back(), 0.9999);
  EXPECT_EQ(plan_tasks(s).size(), 5000u);
  PetscOptionsClear(nullptr);
  set("-seed", seeds_text(6000));
  s = read_sweep_options();
  ASSERT_EQ(s.seed.size(), 6000u);
  EXPECT_EQ(s.seed.back(), 6000u);

  // The same through -options_file, one long line each (6000 x 5000 tasks would be too many).
  PetscOptionsClear(nullptr);
  const std::string path = file("long.opts");
  test::spit(path, "-phi " + phi + "\n-seed " + seeds_text(6000) + "\n");
  ASSERT_EQ(PetscOptionsInsertFile(PETSC_COMM_WORLD, nullptr, path.c_str(), PETSC_TRUE), 0);
  const std::string m = error_of([] { read_sweep_options(); });
  EXPECT_TRUE(contains(m, "1 alpha x 5000 phi x 1 gdot x 6000 seeds = 30000000 tasks")) << m;
}

TEST_F(SweepOptions, OverLongListIsRefusedNotCut) {
  set("-seed", seeds_text(kMaxListValues + 1));
  const std::string m = error_of([] { read_sweep_options(); });
  EXPECT_TRUE(contains(m,
                       "option -seed item 10001 '10001' makes the list longer than 10000 "
                       "values"))
      << m;
  PetscOptionsClear(nullptr);
  set("-alpha", "0:2:0.0001");  // a range that would give 20001 values
  EXPECT_TRUE(contains(error_of([] { read_sweep_options(); }),
                       "option -alpha item 1 '0:2:0.0001' "
                       "makes the list longer than 10000"));
}

TEST_F(SweepOptions, BadValuesNameTheOptionTheValueAndWhatIsAllowed) {
  struct Case {
    const char* option;
    const char* value;
    const char* says;
  };
  const Case cases[] = {
      {"-phi", "0.9:0.8:0.01",
       "option -phi item 1 '0.9:0.8:0.01' has stop 0.8 below start 0.9 (allowed: comma-separated "
       "numbers"},
      {"-phi", "0.8:0.9:0.03", "the grid would end at 0.89, not at the stop 0.9"},
      {"-alpha", "1,abc", "option -alpha item 2 'abc' is not a number (allowed:"},
      {"-alpha", "1,,2", "option -alpha item 2 '' is empty"},
      {"-gdot", "1e-4,0.0001", "option -gdot: the value 1e-04 appears twice"},
      {"-seed", "-1", "option -seed item 1 '-1' is not a non-negative integer"},
      {"-seed", "1:8:0", "option -seed item 1 '1:8:0' has step 0"},
      {"-N", "abc", "option -N 'abc' is not an integer"},
      {"-dt", "0.0x", "option -dt '0.0x' is not a number"},
      {"-strain_for_gdot", "1e-6",
       "option -strain_for_gdot item 1 '1e-6' is not a pair gdot:strain"},
  };
  for (const Case& c : cases) {
    PetscOptionsClear(nullptr);
    set(c.option, c.value);
    const std::string m = error_of([] { read_sweep_options(); });
    EXPECT_TRUE(contains(m, c.says)) << c.option << " " << c.value << ": " << m;
  }
  // An empty list given on its own.
  PetscOptionsClear(nullptr);
  ASSERT_EQ(PetscOptionsSetValue(nullptr, "-alpha", nullptr), 0);
  EXPECT_TRUE(contains(error_of([] { read_sweep_options(); }), "option -alpha is empty"));
  // Out-of-range values are refused by the plan, naming the task and the range.
  PetscOptionsClear(nullptr);
  set("-phi", "0.85,1.5");
  const std::string m = error_of([] { plan_tasks(read_sweep_options()); });
  EXPECT_TRUE(contains(m,
                       "sweep task a0.01_p1.5_g1e-04_s1: option -phi 1.5 is out of range: "
                       "allowed 0 < phi < 1"))
      << m;
}

TEST_F(SweepOptions, StrainForGdot) {
  set("-gdot", "1e-5,1e-6,1e-7");
  set("-strain_for_gdot", "1e-6:50,1e-7:40");
  const std::vector<PlannedTask> t = plan_tasks(read_sweep_options());
  ASSERT_EQ(t.size(), 3u);
  EXPECT_EQ(t[0].params.strain, 150);  // -strain
  EXPECT_EQ(t[1].params.strain, 50);
  EXPECT_EQ(t[2].params.strain, 40);

  PetscOptionsClear(nullptr);
  set("-gdot", "1e-5,1e-6");
  set("-strain_for_gdot", "1e-7:50");
  const std::string m = error_of([] { read_sweep_options(); });
  EXPECT_TRUE(contains(m,
                       "option -strain_for_gdot names gdot 1e-07, which is not one of the "
                       "sweep's rates (allowed: a value of -gdot 1e-05,1e-06)"))
      << m;

  PetscOptionsClear(nullptr);
  set("-strain_for_gdot", "1e-4:ten");
  EXPECT_TRUE(contains(error_of([] { read_sweep_options(); }),
                       "option -strain_for_gdot item 1 '1e-4:ten' has strain 'ten', not a number"));
}

TEST_F(SweepOptions, SpheroRunKeepsScalars) {
  set("-alpha", "0.01,1");
  EXPECT_TRUE(
      contains(error_of([] { read_task_options(); }), "option -alpha '0.01,1' is not a number"));
}

// ---- the model options of sphero-run and sphero-sweep -----------------------------------------

TEST_F(SweepOptions, ModelOptionsAreEveryTaskParameterButTheFourSweptOnes) {
  std::set<std::string> names, keys;
  for (const ModelOption& o : model_options()) {
    EXPECT_TRUE(names.insert(o.name).second) << o.name;
    EXPECT_FALSE(std::string(o.help).empty()) << o.name;
  }
  for (const auto& [k, v] : TaskParams{}.to_map())
    if (k != "alpha" && k != "phi" && k != "gdot" && k != "seed") keys.insert("-" + k);
  EXPECT_EQ(names, keys);
}

TEST_F(SweepOptions, ModelOptionsShareDefaultsAndNames) {
  auto model = [](const TaskParams& p) {
    ArrayMap m = p.to_map();
    for (const char* k : {"alpha", "phi", "gdot", "seed"}) m.erase(k);
    return m;
  };
  // Defaults: nothing given.
  EXPECT_EQ(model(read_task_options()), model(TaskParams{}));
  EXPECT_EQ(model(read_sweep_options().base), model(TaskParams{}));

  // Every model option given by its name: both programs read the same values.
  TaskParams q;
  q.N = 64;
  q.size_ratio = 1.25;
  q.dt = 0.01;
  q.strain = 30;
  q.transient = 5;
  q.sample_every = 0.02;
  q.skin = 0.25;
  q.relax_max_motion = 0.02;
  q.relax_target = 0.4;
  q.relax_max_steps = 1000;
  q.side_weight = 1;
  q.cap_bins = 10;
  q.flat_bins = 11;
  q.theta_bins = 12;
  q.block_samples = 7;
  const ArrayMap want = model(q);
  ASSERT_NE(want, model(TaskParams{}));
  for (const ModelOption& o : model_options()) set(o.name, to_text(want.at(o.name + 1)[0]));
  EXPECT_EQ(model(read_task_options()), want);
  EXPECT_EQ(model(read_sweep_options().base), want);
}

std::string g_help;
PetscErrorCode capture_help(MPI_Comm, const char format[], ...) {
  char buf[8192];
  va_list ap;
  va_start(ap, format);
  std::vsnprintf(buf, sizeof buf, format, ap);
  va_end(ap);
  g_help += buf;
  return 0;
}

// The -help line of `name` in `help` ("" if none).
std::string help_line(const std::string& help, const std::string& name) {
  const std::string start = "\n  " + name + " ";
  const auto at = help.find(start);
  if (at == std::string::npos) return "";
  return help.substr(at + 1, help.find('\n', at + 1) - at - 1);
}

TEST_F(SweepOptions, HelpShowsTheSameModelOptionsInBothPrograms) {
  // PETSc prints each options block's help once per process and remembers every block it has
  // seen, -help or not; forget the earlier tests' blocks.
  ASSERT_EQ(PetscOptionsHelpPrintedDestroy(&PetscOptionsHelpPrintedSingleton), 0);
  ASSERT_EQ(PetscOptionsHelpPrintedCreate(&PetscOptionsHelpPrintedSingleton), 0);
  set("-help", "");
  const auto saved = PetscHelpPrintf;
  PetscHelpPrintf = capture_help;
  g_help.clear();
  read_task_options();
  const std::string run_help = g_help;
  g_help.clear();
  read_sweep_options();
  const std::string sweep_help = g_help;
  PetscHelpPrintf = saved;

  ASSERT_TRUE(contains(run_help, "Task: one (alpha, phi, gdot, seed) run")) << run_help;
  ASSERT_TRUE(contains(sweep_help, "Sweep: every (alpha, phi, gdot, seed)")) << sweep_help;
  for (const ModelOption& o : model_options()) {
    const std::string line = help_line(run_help, o.name);
    EXPECT_TRUE(contains(line, o.help)) << o.name << ": " << line;
    EXPECT_EQ(line, help_line(sweep_help, o.name)) << o.name;
  }
  for (const char* name : {"-alpha", "-phi", "-gdot", "-seed", "-strain_for_gdot"})
    EXPECT_TRUE(contains(help_line(sweep_help, name), "list") ||
                contains(help_line(sweep_help, name), "pairs"))
        << name << ": " << help_line(sweep_help, name);
  EXPECT_TRUE(contains(help_line(sweep_help, "-phi"), "0.845")) << help_line(sweep_help, "-phi");
}

}  // namespace
}  // namespace sphero
