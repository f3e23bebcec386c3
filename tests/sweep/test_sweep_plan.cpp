// The sweep definition: value lists and ranges as exact decimals, seeds, per-rate strains, task
// keys and the Cartesian plan with its validation.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "sphero/core/error.hpp"
#include "sphero/sweep/sweep_plan.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

using test::error_of;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

double dec(const char* text) {
  return std::strtod(text, nullptr);
}

// ---- real lists -----------------------------------------------------------------------------

TEST(RealList, NumbersInWrittenOrder) {
  const std::vector<double> v = parse_real_list("-alpha", "0.01,1,4,0,0.001");
  EXPECT_EQ(v, (std::vector<double>{0.01, 1, 4, 0, 0.001}));
}

TEST(RealList, ExponentFormsAndBlanks) {
  const std::vector<double> v = parse_real_list("-gdot", " 1e-4, 4e-5 ,1E-5,4.0e-6,+1e-6");
  EXPECT_EQ(v, (std::vector<double>{1e-4, 4e-5, 1e-5, 4e-6, 1e-6}));
}

TEST(RealList, RangeValuesAreTheDoublesOfTheirExactDecimals) {
  const std::vector<double> v = parse_real_list("-phi", "0.80:0.90:0.01");
  ASSERT_EQ(v.size(), 11u);
  const char* want[] = {"0.80", "0.81", "0.82", "0.83", "0.84", "0.85",
                        "0.86", "0.87", "0.88", "0.89", "0.90"};
  for (std::size_t k = 0; k < v.size(); ++k) EXPECT_EQ(v[k], dec(want[k])) << want[k];
  // The naive double loop gives 0.8999999999999999 or so at the end; the range gives 0.9.
  EXPECT_EQ(v.back(), 0.9);
  EXPECT_EQ(to_text(v[3]), "0.83");
}

TEST(RealList, FineAndLongRangesHitEveryDecimal) {
  const std::vector<double> v = parse_real_list("-phi", "0.8:0.911:0.0001");
  ASSERT_EQ(v.size(), 1111u);
  for (std::size_t k = 0; k < v.size(); ++k) {
    char text[32];
    std::snprintf(text, sizeof text, "0.%04zu", 8000 + k);
    ASSERT_EQ(v[k], dec(text)) << text;
  }
}

TEST(RealList, RangeOverExponentsAndMixedItems) {
  EXPECT_EQ(parse_real_list("-gdot", "1e-5:5e-5:1e-5"),
            (std::vector<double>{1e-5, 2e-5, 3e-5, 4e-5, 5e-5}));
  EXPECT_EQ(parse_real_list("-alpha", "0,0.5:2:0.5,4"),
            (std::vector<double>{0, 0.5, 1, 1.5, 2, 4}));
  EXPECT_EQ(parse_real_list("-phi", "0.85:0.85:0.01"), (std::vector<double>{0.85}));
}

TEST(RealList, RefusesBadItemsNamingOptionItemAndSyntax) {
  struct Case {
    const char* text;
    const char* says;
  };
  const Case cases[] = {
      {"0.8,,0.9", "item 2 '' is empty"},
      {"0.8,", "item 2 '' is empty"},
      {"abc", "item 1 'abc' is not a number"},
      {"0.8x", "'0.8x' is not a number"},
      {"inf", "'inf' is not a number"},
      {"nan", "'nan' is not a number"},
      {"0x1p-3", "is not a number"},
      {"1e400", "not representable"},
      {"1e-400", "not representable"},
      {"0.8:0.9", "neither a number nor a range"},
      {"0.8:0.9:0.01:1", "neither a number nor a range"},
      {"0.8:0.9:0", "the step must be > 0"},
      {"0.8:0.9:-0.01", "the step must be > 0"},
      {"0.9:0.8:0.01", "stop 0.8 below start 0.9"},
      {"0.8:0.9:0.03", "does not divide stop - start: the grid would end at 0.89"},
      {"0.8::0.01", "empty field"},
      {"0.8:a:0.01", "'a', not a number"},
      {"0.85,0.850", "the value 0.85 appears twice (item 1 '0.85' and item 2 '0.850')"},
      {"0.8:0.9:0.05,0.85", "the value 0.85 appears twice"},
      {"0,-0", "the value 0 appears twice"},
      {"0:1:1e-15", "longer than 10000 values"},
      {"1e-30:1:1e-30", "more than 18 decimal digits"},
      {"0.1234567890123456789:1:1", "more than 18 significant digits"},
  };
  for (const Case& c : cases) {
    const std::string m = error_of([&] { parse_real_list("-phi", c.text); });
    EXPECT_TRUE(contains(m, "option -phi")) << c.text << ": " << m;
    EXPECT_TRUE(contains(m, c.says)) << c.text << ": " << m;
    EXPECT_TRUE(contains(m, "allowed: comma-separated numbers")) << c.text << ": " << m;
  }
  EXPECT_TRUE(contains(error_of([] { parse_real_list("-alpha", ""); }), "option -alpha is empty"));
  EXPECT_TRUE(contains(error_of([] { parse_real_list("-alpha", "  "); }), "is empty"));
}

TEST(RealList, AtMostTheLimitOfValues) {
  std::string text;
  for (std::size_t k = 0; k < kMaxListValues; ++k) text += (k ? "," : "") + std::to_string(k);
  EXPECT_EQ(parse_real_list("-alpha", text).size(), kMaxListValues);
  EXPECT_EQ(parse_real_list("-alpha", "1:10000:1").size(), kMaxListValues);
  const std::string m = error_of([&] { parse_real_list("-alpha", text + ",10000"); });
  EXPECT_TRUE(contains(m, "item 10001 '10000' makes the list longer than 10000")) << m;
  EXPECT_TRUE(contains(error_of([] { parse_real_list("-alpha", "0:10000:1"); }), "longer"));
}

// ---- seeds ----------------------------------------------------------------------------------

TEST(SeedList, IntegersAndRanges) {
  EXPECT_EQ(parse_seed_list("-seed", "1:8"), (std::vector<std::uint64_t>{1, 2, 3, 4, 5, 6, 7, 8}));
  EXPECT_EQ(parse_seed_list("-seed", "0, 10:20:5,9007199254740992"),
            (std::vector<std::uint64_t>{0, 10, 15, 20, 9007199254740992ULL}));
  EXPECT_EQ(parse_seed_list("-seed", "7:7"), (std::vector<std::uint64_t>{7}));
}

TEST(SeedList, RefusesBadItems) {
  struct Case {
    const char* text;
    const char* says;
  };
  const Case cases[] = {
      {"", "is empty"},
      {"1,,2", "item 2 '' is empty"},
      {"-1", "not a non-negative integer"},
      {"1.5", "not a non-negative integer"},
      {"1e3", "not a non-negative integer"},
      {"9007199254740993", "above 2^53"},
      {"123456789012345678901234", "above 2^53"},
      {"8:1", "stop 1 below start 8"},
      {"1:8:0", "step must be > 0"},
      {"1:8:2", "does not divide stop - start: the grid would end at 7"},
      {"1:2:3:4", "neither an integer nor a range"},
      {"1:x", "'x', not a non-negative integer"},
      {"1:4,4", "the value 4 appears twice"},
      {"1:20000", "longer than 10000"},
  };
  for (const Case& c : cases) {
    const std::string m = error_of([&] { parse_seed_list("-seed", c.text); });
    EXPECT_TRUE(contains(m, "option -seed")) << c.text << ": " << m;
    EXPECT_TRUE(contains(m, c.says)) << c.text << ": " << m;
    EXPECT_TRUE(contains(m, "allowed: comma-separated integers 0 .. 2^53")) << c.text << ": " << m;
  }
}

// ---- strain per rate ------------------------------------------------------------------------

TEST(StrainForGdot, Pairs) {
  const std::vector<GdotStrain> p = parse_strain_for_gdot("-strain_for_gdot", "1e-6:50, 1e-7:40.5");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_EQ(p[0].gdot, 1e-6);
  EXPECT_EQ(p[0].strain, 50);
  EXPECT_EQ(p[1].gdot, 1e-7);
  EXPECT_EQ(p[1].strain, 40.5);
  EXPECT_TRUE(parse_strain_for_gdot("-strain_for_gdot", "").empty());
}

TEST(StrainForGdot, RefusesMalformedPairs) {
  struct Case {
    const char* text;
    const char* says;
  };
  const Case cases[] = {
      {"1e-6", "is not a pair gdot:strain"},
      {"1e-6:50:1", "is not a pair gdot:strain"},
      {"1e-6:", "strain '', not a number"},
      {":50", "gdot '', not a number"},
      {"x:50", "gdot 'x', not a number"},
      {"1e-6:fifty", "strain 'fifty', not a number"},
      {"1e-6:0", "the strain must be > 0"},
      {"1e-6:-5", "the strain must be > 0"},
      {"0:5", "gdot must be > 0"},
      {"1e-6:50,,1e-7:50", "item 2 '' is empty"},
      {"1e-6:50,0.000001:40", "names gdot 1e-06 again (item 1 '1e-6:50')"},
  };
  for (const Case& c : cases) {
    const std::string m = error_of([&] { parse_strain_for_gdot("-strain_for_gdot", c.text); });
    EXPECT_TRUE(contains(m, "option -strain_for_gdot")) << c.text << ": " << m;
    EXPECT_TRUE(contains(m, c.says)) << c.text << ": " << m;
    EXPECT_TRUE(contains(m, "allowed: comma-separated pairs gdot:strain")) << c.text << ": " << m;
  }
}

// ---- keys -----------------------------------------------------------------------------------

TEST(TaskKey, FixedFormat) {
  // These texts name files and archive slots of existing sweeps: they must never change.
  EXPECT_EQ(task_key(1, 0.85, 0.001, 1), "a1_p0.85_g0.001_s1");
  EXPECT_EQ(task_key(0.01, 0.8454, 1e-5, 3), "a0.01_p0.8454_g1e-05_s3");
  EXPECT_EQ(task_key(0, 0.843, 1e-4, 0), "a0_p0.843_g1e-04_s0");
  EXPECT_EQ(task_key(4, 0.905, 4e-7, 9007199254740992ULL), "a4_p0.905_g4e-07_s9007199254740992");
  EXPECT_EQ(task_key(0.001, 0.9, 4e-5, 12), "a0.001_p0.9_g4e-05_s12");
  EXPECT_EQ(task_key(-0.0, 0.5, 1, 1), task_key(0.0, 0.5, 1, 1));
}

TEST(TaskKey, SameDoubleSameKeyWhateverTheText) {
  const double a = parse_real_list("-phi", "0.850")[0];
  const double b = parse_real_list("-phi", "0.85")[0];
  const double c = parse_real_list("-phi", "0.80:0.90:0.05")[1];
  const double d = parse_real_list("-phi", "85e-2")[0];
  EXPECT_EQ(task_key(1, a, 1e-3, 1), "a1_p0.85_g0.001_s1");
  EXPECT_EQ(task_key(1, b, 1e-3, 1), task_key(1, a, 1e-3, 1));
  EXPECT_EQ(task_key(1, c, 1e-3, 1), task_key(1, a, 1e-3, 1));
  EXPECT_EQ(task_key(1, d, 1e-3, 1), task_key(1, a, 1e-3, 1));
}

TEST(TaskKey, UniqueOverAGridAndFilesystemSafe) {
  const std::vector<double> alpha =
      parse_real_list("-alpha", "0,0.001,0.01,0.03,0.06,0.12,0.25,0.5,1,2,4");
  const std::vector<double> phi = parse_real_list("-phi", "0.8:0.92:0.001");
  const std::vector<double> gdot =
      parse_real_list("-gdot", "1e-4,4e-5,1e-5,4e-6,1e-6,4e-7,1e-7,1e-3:1e-2:1e-3");
  const std::vector<std::uint64_t> seed = parse_seed_list("-seed", "1:4,1000000,9007199254740992");
  std::set<std::string> keys;
  std::size_t n = 0;
  for (double a : alpha)
    for (double p : phi)
      for (double g : gdot)
        for (std::uint64_t s : seed) {
          const std::string k = task_key(a, p, g, s);
          ++n;
          keys.insert(k);
          ASSERT_EQ(k.find_first_not_of("0123456789aegps._-+"), std::string::npos) << k;
        }
  EXPECT_EQ(keys.size(), n);
}

// ---- plan -----------------------------------------------------------------------------------

SweepSpec small_spec() {
  SweepSpec s;
  s.alpha = {0.01, 1};
  s.phi = {0.84, 0.85};
  s.gdot = {1e-3, 1e-4};
  s.seed = {1, 2};
  s.base.N = 64;
  s.base.strain = 10;
  s.base.transient = 2;
  return s;
}

TEST(Plan, CartesianOrderAlphaPhiGdotSeed) {
  const SweepSpec s = small_spec();
  const std::vector<PlannedTask> t = plan_tasks(s);
  ASSERT_EQ(t.size(), 16u);
  std::size_t k = 0;
  for (double a : s.alpha)
    for (double p : s.phi)
      for (double g : s.gdot)
        for (std::uint64_t seed : s.seed) {
          EXPECT_EQ(t[k].params.alpha, a);
          EXPECT_EQ(t[k].params.phi, p);
          EXPECT_EQ(t[k].params.gdot, g);
          EXPECT_EQ(t[k].params.seed, seed);
          EXPECT_EQ(t[k].key, task_key(a, p, g, seed));
          EXPECT_EQ(t[k].params.N, 64);
          EXPECT_EQ(t[k].params.strain, 10);
          EXPECT_EQ(t[k].params.transient, 2);
          ++k;
        }
  EXPECT_EQ(t[0].key, "a0.01_p0.84_g0.001_s1");
  EXPECT_EQ(t[15].key, "a1_p0.85_g1e-04_s2");
}

TEST(Plan, SameSpecSamePlan) {
  const std::vector<PlannedTask> a = plan_tasks(small_spec()), b = plan_tasks(small_spec());
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_EQ(a[k].key, b[k].key);
    EXPECT_EQ(a[k].params.to_map(), b[k].params.to_map());
  }
}

TEST(Plan, StrainForGdotTakesItsOwnStrain) {
  SweepSpec s = small_spec();
  s.strain_for_gdot = {{1e-4, 6}};
  for (const PlannedTask& t : plan_tasks(s))
    EXPECT_EQ(t.params.strain, t.params.gdot == 1e-4 ? 6 : 10) << t.key;
}

TEST(Plan, StrainForGdotMustNameASweepRate) {
  SweepSpec s = small_spec();
  s.strain_for_gdot = {{1e-6, 6}};
  const std::string m = error_of([&] { plan_tasks(s); });
  EXPECT_TRUE(contains(m,
                       "option -strain_for_gdot names gdot 1e-06, which is not one of the "
                       "sweep's rates (allowed: a value of -gdot 0.001,1e-04)"))
      << m;
}

TEST(Plan, InvalidTaskIsNamed) {
  SweepSpec s = small_spec();
  s.phi = {0.85, 1.2};
  std::string m = error_of([&] { plan_tasks(s); });
  EXPECT_TRUE(contains(m, "sweep task a0.01_p1.2_g0.001_s1: option -phi 1.2 is out of range")) << m;

  s = small_spec();
  s.strain_for_gdot = {{1e-4, 1}};  // below the transient 2
  m = error_of([&] { plan_tasks(s); });
  EXPECT_TRUE(contains(m,
                       "sweep task a0.01_p0.84_g1e-04_s1 (its strain 1 is from "
                       "-strain_for_gdot): option -transient 2 is out of range"))
      << m;

  s = small_spec();
  s.base.N = 8;  // box too small for the nearest-image rule
  m = error_of([&] { plan_tasks(s); });
  EXPECT_TRUE(contains(m, "sweep task a0.01_p0.84_g0.001_s1: option -N 8 is too small")) << m;
}

TEST(Plan, RefusesEmptyRepeatedAndHugeLists) {
  SweepSpec s = small_spec();
  s.seed.clear();
  EXPECT_TRUE(contains(error_of([&] { plan_tasks(s); }), "option -seed has no values"));
  s = small_spec();
  s.alpha = {1, 1};
  EXPECT_TRUE(contains(error_of([&] { plan_tasks(s); }), "option -alpha: the value 1 appears"));
  s = small_spec();
  s.phi = {0.85, std::nan("")};
  EXPECT_TRUE(contains(error_of([&] { plan_tasks(s); }), "option -phi has a value that is not a"));
  s = small_spec();
  s.alpha.assign(kMaxListValues + 1, 1);
  EXPECT_TRUE(contains(error_of([&] { plan_tasks(s); }), "has 10001 values; allowed at most"));
  s = small_spec();
  s.phi = parse_real_list("-phi", "0.5:0.6:0.0001");    // 1001
  s.gdot = parse_real_list("-gdot", "1e-4:1e-2:1e-4");  // 100
  s.seed = parse_seed_list("-seed", "1:20");
  const std::string m = error_of([&] { plan_tasks(s); });
  EXPECT_TRUE(contains(m,
                       "2 alpha x 1001 phi x 100 gdot x 20 seeds = 4004000 tasks; allowed at "
                       "most 1000000"))
      << m;
}

}  // namespace
}  // namespace sphero
