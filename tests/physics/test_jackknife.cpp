#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "ar1.hpp"
#include "sample_stats.hpp"
#include "sphero/stats/block_average.hpp"
#include "sphero/stats/jackknife.hpp"

namespace sphero {
namespace {

using test::ar1;

double ratio(const std::vector<double>& m) {
  return m[0] / m[1];
}

// a = 5 + x, b = 3 + x/2 + y with x, y independent AR(1) (rho = 0.9, tau_int = 9.5).
// Why 20% is a safe bound: the replica spread of 200 replicas is known to 1/sqrt(2*199) = 5%, the
// RMS jackknife error to well under 1%, and the chosen blocks (256 samples, ~27 tau_int) leave it
// ~2% low, so 20% is about 4 standard deviations.
// Why up to 4 unconverged block choices: the choice fails in about 1 replica in 1400 (20 in 28000
// tried: false alarms of the M test, block_average.hpp, push a series to too few blocks), so 200
// replicas have 0.14 on average (0.2 at the upper 95% limit): 5 or more with a probability below
// 3e-6, while all 200 converge in only ~85% of seeds.
TEST(Jackknife, StochasticRatioErrorMatchesReplicaSpread) {
  const std::size_t n = std::size_t{1} << 16;
  const int replicas = 200;
  test::Rng rng(4242);
  double sum_r = 0.0;
  double sum_r2 = 0.0;
  double sum_err2 = 0.0;
  int converged = 0;
  for (int k = 0; k < replicas; ++k) {
    const std::vector<double> x = ar1(n, 0.9, rng);
    const std::vector<double> y = ar1(n, 0.9, rng);
    std::vector<double> a(n), b(n);
    for (std::size_t t = 0; t < n; ++t) {
      a[t] = 5.0 + x[t];
      b[t] = 3.0 + 0.5 * x[t] + y[t];
    }
    const BlockSizeChoice choice = choose_block_size({a, b});
    if (choice.converged) ++converged;
    const JackknifeResult jk = jackknife({a, b}, BlockSize{choice.block_size}, ratio);
    sum_r += jk.value;
    sum_r2 += jk.value * jk.value;
    sum_err2 += jk.error * jk.error;
  }
  const double dr = static_cast<double>(replicas);
  const double mean_r = sum_r / dr;
  const double spread = std::sqrt((sum_r2 - dr * mean_r * mean_r) / (dr - 1.0));
  const double rms_err = std::sqrt(sum_err2 / dr);
  std::cout << "ratio: replica spread " << spread << ", RMS jackknife error " << rms_err
            << " (ratio " << rms_err / spread << "), " << converged << "/" << replicas
            << " block choices converged\n";
  EXPECT_NEAR(rms_err / spread, 1.0, 0.2);
  EXPECT_GE(converged, replicas - 4);
  EXPECT_NEAR(mean_r, 5.0 / 3.0, 5.0 * spread);
}

// For a linear f the jackknife reduces to the blocking error of the same combination; a wrong
// (N-1)/N factor would be off by 1/(2N), far above the tolerance, for every N here.
TEST(Jackknife, LinearFunctionEqualsBlockingError) {
  const std::size_t n = std::size_t{1} << 14;
  test::Rng rng(17);
  const std::vector<double> a = ar1(n, 0.8, rng);
  const std::vector<double> b = ar1(n, 0.3, rng);
  std::vector<double> c(n);
  for (std::size_t t = 0; t < n; ++t) c[t] = 2.0 * a[t] - 3.0 * b[t];
  const BlockingResult blocking = blocking_analysis(c);
  const auto linear = [](const std::vector<double>& m) { return 2.0 * m[0] - 3.0 * m[1] + 1.0; };
  for (std::size_t l = 0; l < blocking.levels.size(); ++l) {
    const BlockingLevel& lv = blocking.levels[l];
    const JackknifeResult jk = jackknife({a, b}, BlockSize{lv.block_size}, linear);
    ASSERT_EQ(jk.num_blocks, lv.num_blocks);
    EXPECT_EQ(jk.block_size, lv.block_size);
    EXPECT_NEAR(jk.error, lv.error, 1e-10 * lv.error) << "level " << l;
    EXPECT_NEAR(jk.value, blocking.mean + 1.0, 1e-12);
    EXPECT_NEAR(jk.bias_corrected, jk.value, 1e-10);
  }
}

// Block size 1, f = mean^2: the bias-corrected jackknife estimate is exactly
// xbar^2 - s^2 / n (s^2 the unbiased sample variance), the unbiased estimator of mu^2.
TEST(Jackknife, BiasCorrectedSquareIsUnbiasedEstimator) {
  test::Rng rng(23);
  const std::size_t n = 500;
  std::vector<double> x(n);
  for (double& v : x) v = rng.normal(0.7, 1.3);
  const double mean = test::sample_mean(x), s2 = test::sample_variance(x);

  const JackknifeResult jk =
      jackknife({x}, BlockSize{1}, [](const std::vector<double>& m) { return m[0] * m[0]; });
  EXPECT_NEAR(jk.value, mean * mean, 1e-12);
  EXPECT_NEAR(jk.bias_corrected, mean * mean - s2 / static_cast<double>(n), 1e-12);
  // Delta method, exact here up to O(1/n^2): error = 2 |xbar| s / sqrt(n).
  EXPECT_NEAR(jk.error, 2.0 * std::abs(mean) * std::sqrt(s2 / static_cast<double>(n)),
              0.02 * jk.error);
}

// Unequal blocks: n = 10 in 3 blocks is [0,3), [3,6), [6,10); checked against the definition.
TEST(Jackknife, UnequalBlocksFollowTheDefinition) {
  const std::vector<double> a = {1.0, 4.0, 2.0, 8.0, 5.0, 7.0, 3.0, 9.0, 6.0, 2.5};
  const std::vector<double> b = {2.0, 1.0, 3.0, 2.5, 4.0, 1.5, 2.0, 3.5, 1.0, 2.0};
  const std::vector<std::size_t> start = {0, 3, 6, 10};
  const auto f = [](const std::vector<double>& m) { return m[0] * m[0] / m[1]; };

  double sa = 0.0;
  double sb = 0.0;
  for (std::size_t t = 0; t < 10; ++t) {
    sa += a[t];
    sb += b[t];
  }
  std::vector<double> theta;
  for (std::size_t i = 0; i < 3; ++i) {
    double ra = sa;
    double rb = sb;
    for (std::size_t t = start[i]; t < start[i + 1]; ++t) {
      ra -= a[t];
      rb -= b[t];
    }
    const double len = static_cast<double>(10 - (start[i + 1] - start[i]));
    theta.push_back(f({ra / len, rb / len}));
  }
  const double bar = (theta[0] + theta[1] + theta[2]) / 3.0;
  double ss = 0.0;
  for (double t : theta) ss += (t - bar) * (t - bar);
  const double value = f({sa / 10.0, sb / 10.0});

  const JackknifeResult jk = jackknife({a, b}, NumBlocks{3}, f);
  EXPECT_EQ(jk.num_blocks, 3u);
  EXPECT_EQ(jk.block_size, 3u);
  EXPECT_NEAR(jk.value, value, 1e-12);
  EXPECT_NEAR(jk.error, std::sqrt(2.0 / 3.0 * ss), 1e-12);
  EXPECT_NEAR(jk.bias_corrected, 3.0 * value - 2.0 * bar, 1e-12);

  // BlockSize{3} on 10 samples also gives 3 blocks, hence the same result.
  const JackknifeResult by_size = jackknife({a, b}, BlockSize{3}, f);
  EXPECT_EQ(by_size.num_blocks, 3u);
  EXPECT_EQ(by_size.error, jk.error);
}

TEST(Jackknife, MultiOutputMatchesScalarCalls) {
  test::Rng rng(31);
  const std::size_t n = 20000;
  std::vector<double> a = ar1(n, 0.9, rng);
  std::vector<double> b = ar1(n, 0.5, rng);
  std::vector<double> c = ar1(n, 0.7, rng);
  for (std::size_t t = 0; t < n; ++t) {
    a[t] += 4.0;
    b[t] += 2.0;
    c[t] = 1.0 + 0.5 * c[t] + 0.2 * a[t];
  }
  const ScalarFunction f0 = [](const std::vector<double>& m) { return m[0] / m[1]; };
  const ScalarFunction f1 = [](const std::vector<double>& m) { return m[0] - m[1] * m[2]; };
  const ScalarFunction f2 = [](const std::vector<double>& m) { return std::log(m[2]); };
  const VectorFunction all = [&](const std::vector<double>& m) {
    return std::vector<double>{f0(m), f1(m), f2(m)};
  };
  const JackknifeMultiResult multi = jackknife_multi({a, b, c}, BlockSize{256}, all);
  ASSERT_EQ(multi.value.size(), 3u);
  ASSERT_EQ(multi.error.size(), 3u);
  ASSERT_EQ(multi.bias_corrected.size(), 3u);
  const ScalarFunction fs[3] = {f0, f1, f2};
  for (std::size_t q = 0; q < 3; ++q) {
    const JackknifeResult single = jackknife({a, b, c}, BlockSize{256}, fs[q]);
    EXPECT_EQ(multi.value[q], single.value);
    EXPECT_EQ(multi.error[q], single.error);
    EXPECT_EQ(multi.bias_corrected[q], single.bias_corrected);
    EXPECT_EQ(multi.num_blocks, single.num_blocks);
    EXPECT_GT(single.error, 0.0);
  }
  const JackknifeMultiResult by_count = jackknife_multi({a, b, c}, NumBlocks{78}, all);
  EXPECT_EQ(by_count.num_blocks, 78u);
  EXPECT_EQ(by_count.error, multi.error);
}

// As a rule blocks of 16-64 samples for the fast series and 512-1024 for the slow one. Not a
// 5-sigma test: a false alarm of the M test (block_average.hpp) gives the fast series blocks as
// long as the slow one's in about 1 seed in 170 (9 of 1500 tried), unconverged ones in 1 in 750.
TEST(Jackknife, ChooseBlockSizeTakesTheLongestPlateau) {
  test::Rng rng(57);
  const std::size_t n = std::size_t{1} << 17;
  const std::vector<double> fast = ar1(n, 0.5, rng);
  const std::vector<double> slow = ar1(n, 0.97, rng);
  const BlockSizeChoice choice = choose_block_size({fast, slow});
  ASSERT_EQ(choice.per_series.size(), 2u);
  const std::size_t fast_size = blocking_analysis(fast).block_size;
  const std::size_t slow_size = blocking_analysis(slow).block_size;
  EXPECT_EQ(choice.per_series[0].block_size, fast_size);
  EXPECT_EQ(choice.per_series[1].block_size, slow_size);
  EXPECT_LT(fast_size, slow_size);
  EXPECT_EQ(choice.block_size, slow_size);
  EXPECT_EQ(plateau_block_size(choice.per_series), slow_size);
  EXPECT_TRUE(choice.converged);
  EXPECT_EQ(plateau_block_size({}), 0u);

  // Too short for the slow series: not converged.
  const std::vector<double> short_slow(slow.begin(), slow.begin() + 2000);
  const std::vector<double> short_fast(fast.begin(), fast.begin() + 2000);
  EXPECT_FALSE(choose_block_size({short_fast, short_slow}).converged);
}

TEST(Jackknife, ConstantSeriesHaveZeroError) {
  const std::vector<double> a(1000, 2.0);
  const std::vector<double> b(1000, 4.0);
  const JackknifeResult jk = jackknife({a, b}, NumBlocks{50}, ratio);
  EXPECT_EQ(jk.value, 0.5);
  EXPECT_EQ(jk.error, 0.0);
  EXPECT_EQ(jk.bias_corrected, 0.5);
}

TEST(Jackknife, FewerThanTwoBlocksGiveNaNError) {
  const std::vector<double> a = {1.0, 2.0, 3.0, 4.0};
  const std::vector<double> b = {2.0, 2.0, 2.0, 2.0};
  const JackknifeResult one = jackknife({a, b}, BlockSize{3}, ratio);
  EXPECT_EQ(one.num_blocks, 1u);
  EXPECT_EQ(one.value, 1.25);
  EXPECT_TRUE(std::isnan(one.error));
  EXPECT_TRUE(std::isnan(one.bias_corrected));
  EXPECT_TRUE(std::isnan(jackknife({a, b}, BlockSize{5}, ratio).error));
  EXPECT_TRUE(std::isnan(jackknife({a, b}, NumBlocks{1}, ratio).error));

  // Empty series: nothing to average, f is not called.
  const std::vector<double> empty;
  int calls = 0;
  const JackknifeResult none = jackknife({empty, empty}, BlockSize{1}, [&calls](const auto&) {
    ++calls;
    return 0.0;
  });
  EXPECT_EQ(calls, 0);
  EXPECT_TRUE(std::isnan(none.value));
  EXPECT_TRUE(std::isnan(none.error));
}

TEST(Jackknife, NonFiniteSamplesPropagate) {
  std::vector<double> a(100, 1.0);
  const std::vector<double> b(100, 2.0);
  a[10] = std::numeric_limits<double>::quiet_NaN();
  const JackknifeResult jk = jackknife({a, b}, NumBlocks{10}, ratio);
  EXPECT_TRUE(std::isnan(jk.value));
  EXPECT_TRUE(std::isnan(jk.error));
}

TEST(Jackknife, BadArgumentsThrowWithClearMessages) {
  const std::vector<double> a(100, 1.0);
  const std::vector<double> b(99, 1.0);
  try {
    jackknife({a, b}, BlockSize{10}, ratio);
    FAIL() << "mismatched lengths accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("length 99"), std::string::npos) << e.what();
  }
  EXPECT_THROW(jackknife_multi({a, b}, NumBlocks{10},
                               [](const std::vector<double>&) { return std::vector<double>{}; }),
               std::invalid_argument);
  EXPECT_THROW(choose_block_size({a, b}), std::invalid_argument);
  EXPECT_THROW(choose_block_size({}), std::invalid_argument);
  EXPECT_THROW(jackknife({}, BlockSize{10}, ratio), std::invalid_argument);
  EXPECT_THROW(jackknife({a, a}, BlockSize{0}, ratio), std::invalid_argument);
  EXPECT_THROW(jackknife({a, a}, NumBlocks{0}, ratio), std::invalid_argument);
  EXPECT_THROW(jackknife({a, a}, NumBlocks{101}, ratio), std::invalid_argument);
  EXPECT_THROW(jackknife({SeriesView(nullptr, 100), SeriesView(a)}, BlockSize{10}, ratio),
               std::invalid_argument);

  // f must return the same number of outputs every time.
  int calls = 0;
  const VectorFunction changing = [&calls](const std::vector<double>& m) {
    return std::vector<double>(calls++ == 0 ? 2 : 1, m[0]);
  };
  EXPECT_THROW(jackknife_multi({a, a}, NumBlocks{10}, changing), std::invalid_argument);
}

}  // namespace
}  // namespace sphero
