#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <vector>

#include "ar1.hpp"
#include "sample_stats.hpp"
#include "sphero/stats/block_average.hpp"

namespace sphero {
namespace {

using test::ar1;

// Exact var(xbar) for the series above.
double ar1_mean_variance(std::size_t n, double rho) {
  const double dn = static_cast<double>(n);
  return (1.0 / dn) * (1.0 + rho) / (1.0 - rho) -
         2.0 * rho * (1.0 - std::pow(rho, dn)) / (dn * dn * (1.0 - rho) * (1.0 - rho));
}

struct ReplicaCounts {
  int within = 0;  // converged and |error / exact - 1| < tolerance
  int converged = 0;
};

ReplicaCounts run_ar1_replicas(std::size_t n, double rho, int replicas, double tolerance,
                               std::uint64_t seed) {
  test::Rng rng(seed);
  const double exact = std::sqrt(ar1_mean_variance(n, rho));
  ReplicaCounts counts;
  for (int r = 0; r < replicas; ++r) {
    const BlockingResult b = blocking_analysis(ar1(n, rho, rng));
    if (b.converged) ++counts.converged;
    if (b.converged && std::abs(b.error / exact - 1.0) < tolerance) ++counts.within;
  }
  return counts;
}

// Why 90/100 within 15% is a safe bound: rule (c) stops at blocks of >= 16 (tau_int - 1/2)
// samples, 256 for rho = 0.9 and 512 for rho = 0.95. There the error is low by ~2% (bias
// ~(tau_int - 1/2) / (2 m)) and its noise is 1/sqrt(2 N_blocks) = 2-3%, so 15% is ~5 standard
// deviations: the expected number of misses is far below 1, and 90 leaves room for the bias.
TEST(BlockAverage, StochasticAR1Rho09ErrorWithin15PercentOfExact) {
  const ReplicaCounts c = run_ar1_replicas(std::size_t{1} << 18, 0.9, 100, 0.15, 20240601);
  std::cout << "AR(1) rho=0.9 n=2^18: " << c.within << "/100 within 15%, " << c.converged
            << "/100 converged\n";
  EXPECT_GE(c.within, 90);
  EXPECT_GE(c.converged, 90);
}

// Same bound, a longer correlation (tau_int = 19.5) and a length that is not a power of two, so
// the levels drop trailing samples.
TEST(BlockAverage, StochasticAR1Rho095NonPowerOfTwoWithin15PercentOfExact) {
  const ReplicaCounts c = run_ar1_replicas(300000, 0.95, 100, 0.15, 777);
  std::cout << "AR(1) rho=0.95 n=300000: " << c.within << "/100 within 15%, " << c.converged
            << "/100 converged\n";
  EXPECT_GE(c.within, 90);
  EXPECT_GE(c.converged, 90);
}

// n = 256 with tau_int ~ 100 spans about one correlation time: rule (c) asks for blocks of ~1600
// samples, and the levels that still have >= 32 blocks (blocks <= 8) are strongly correlated.
// The flag must stay false; allowing 2/100 covers a freak replica (none in 20000 tried).
TEST(BlockAverage, StochasticShortSeriesIsNotConverged) {
  test::Rng rng(99);
  int converged = 0;
  for (int r = 0; r < 100; ++r) {
    if (blocking_analysis(ar1(256, 0.99, rng)).converged) ++converged;
  }
  std::cout << "AR(1) rho=0.99 n=256: " << converged << "/100 converged\n";
  EXPECT_LE(converged, 2);
}

TEST(BlockAverage, UncorrelatedLevelZeroIsNaiveError) {
  test::Rng rng(5);
  const std::size_t n = std::size_t{1} << 16;
  std::vector<double> x(n);
  for (double& v : x) v = rng.normal(1.0, 2.0);
  const double mean = test::sample_mean(x);
  const double naive = std::sqrt(test::sample_variance(x) / static_cast<double>(n));

  const BlockingResult b = blocking_analysis(x);
  ASSERT_FALSE(b.levels.empty());
  EXPECT_NEAR(b.mean, mean, 1e-12);
  EXPECT_NEAR(b.levels[0].error, naive, 1e-12 * naive);
  EXPECT_NEAR(b.error, naive, 0.05 * naive);
  EXPECT_TRUE(b.converged);
  EXPECT_NEAR(b.tau_int, 0.5, 0.05);
}

// Each level against a direct computation from the definition on the truncated series.
TEST(BlockAverage, LevelsMatchDirectBlockMeans) {
  test::Rng rng(11);
  const std::size_t n = 1000;
  const std::vector<double> x = ar1(n, 0.7, rng);
  const BlockingResult b = blocking_analysis(x);
  ASSERT_EQ(b.levels.size(), 9u);  // N_l = 1000, 500, ..., 3
  for (std::size_t l = 0; l < b.levels.size(); ++l) {
    const std::size_t m = std::size_t{1} << l;
    const std::size_t nb = n / m;
    std::vector<double> blocks(nb, 0.0);
    for (std::size_t i = 0; i < nb; ++i) {
      for (std::size_t t = 0; t < m; ++t) blocks[i] += x[i * m + t];
      blocks[i] /= static_cast<double>(m);
    }
    double bm = 0.0;
    for (double v : blocks) bm += v;
    bm /= static_cast<double>(nb);
    double c0 = 0.0;
    double c1 = 0.0;
    for (std::size_t i = 0; i < nb; ++i) c0 += (blocks[i] - bm) * (blocks[i] - bm);
    for (std::size_t i = 0; i + 1 < nb; ++i) c1 += (blocks[i] - bm) * (blocks[i + 1] - bm);
    const double err = std::sqrt(c0 / (static_cast<double>(nb) * static_cast<double>(nb - 1)));
    const BlockingLevel& lv = b.levels[l];
    EXPECT_EQ(lv.level, l);
    EXPECT_EQ(lv.block_size, m);
    EXPECT_EQ(lv.num_blocks, nb);
    EXPECT_NEAR(lv.error, err, 1e-12 * err);
    EXPECT_NEAR(lv.error_uncertainty, err / std::sqrt(2.0 * static_cast<double>(nb - 1)),
                1e-12 * err);
    EXPECT_NEAR(lv.lag1_correlation, c1 / c0, 1e-10);
  }
  // The M statistic is cumulative from the top, so it never increases with level.
  for (std::size_t l = 1; l < b.levels.size(); ++l) {
    EXPECT_LE(b.levels[l].m_statistic, b.levels[l - 1].m_statistic);
  }
  EXPECT_EQ(b.block_size, std::size_t{1} << b.level);
  EXPECT_EQ(b.error, b.levels[b.level].error);
}

TEST(BlockAverage, ConstantSeriesHasZeroError) {
  const std::vector<double> x(1000, 0.1);
  const BlockingResult b = blocking_analysis(x);
  EXPECT_EQ(b.mean, 0.1);
  EXPECT_EQ(b.error, 0.0);
  EXPECT_EQ(b.error_uncertainty, 0.0);
  EXPECT_TRUE(b.converged);
}

TEST(BlockAverage, LargeOffsetDoesNotChangeError) {
  test::Rng rng(3);
  std::vector<double> x = ar1(1 << 14, 0.5, rng);
  const BlockingResult plain = blocking_analysis(x);
  for (double& v : x) v += 1e9;
  const BlockingResult shifted = blocking_analysis(x);
  EXPECT_EQ(plain.level, shifted.level);
  EXPECT_NEAR(shifted.error, plain.error, 1e-6 * plain.error);
  EXPECT_NEAR(shifted.mean - 1e9, plain.mean, 1e-6);
}

TEST(BlockAverage, TinySeriesGiveNaNNotConverged) {
  const BlockingResult empty = blocking_analysis(std::vector<double>{});
  EXPECT_TRUE(std::isnan(empty.mean));
  EXPECT_TRUE(std::isnan(empty.error));
  EXPECT_FALSE(empty.converged);
  EXPECT_TRUE(empty.levels.empty());
  EXPECT_EQ(empty.num_samples, 0u);

  const BlockingResult one = blocking_analysis(std::vector<double>{2.5});
  EXPECT_EQ(one.mean, 2.5);
  EXPECT_TRUE(std::isnan(one.error));
  EXPECT_TRUE(std::isnan(one.error_uncertainty));
  EXPECT_FALSE(one.converged);
  EXPECT_TRUE(one.levels.empty());

  const BlockingResult null_empty = blocking_analysis(nullptr, 0);
  EXPECT_TRUE(std::isnan(null_empty.mean));
  EXPECT_FALSE(null_empty.converged);

  // Too few blocks for the convergence rule, however uncorrelated.
  const BlockingResult few = blocking_analysis(std::vector<double>{1.0, -1.0, 0.5, 2.0, -0.3});
  EXPECT_TRUE(std::isfinite(few.error));
  EXPECT_FALSE(few.converged);
}

TEST(BlockAverage, NonFiniteSamplesGiveNaN) {
  std::vector<double> x(100, 1.0);
  x[37] = std::numeric_limits<double>::quiet_NaN();
  const BlockingResult b = blocking_analysis(x);
  EXPECT_TRUE(std::isnan(b.mean));
  EXPECT_TRUE(std::isnan(b.error));
  EXPECT_FALSE(b.converged);
  EXPECT_TRUE(b.levels.empty());

  x[37] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isnan(blocking_analysis(x).error));
  x[37] = 1.0;
  x[0] = -std::numeric_limits<double>::infinity();
  EXPECT_FALSE(blocking_analysis(x).converged);
}

TEST(BlockAverage, PointerAndVectorAgreeAndBadArgumentsThrow) {
  test::Rng rng(8);
  const std::vector<double> x = ar1(5000, 0.8, rng);
  const BlockingResult a = blocking_analysis(x);
  const BlockingResult b = blocking_analysis(x.data(), x.size());
  EXPECT_EQ(a.error, b.error);
  EXPECT_EQ(a.level, b.level);
  EXPECT_THROW(blocking_analysis(nullptr, 10), std::invalid_argument);
  BlockingOptions opts;
  opts.min_blocks = 1;
  EXPECT_THROW(blocking_analysis(x, opts), std::invalid_argument);
}

TEST(BlockAverage, MinBlocksControlsConvergedFlag) {
  test::Rng rng(21);
  const std::vector<double> x = ar1(4096, 0.0, rng);
  BlockingOptions opts;
  opts.min_blocks = 8192;  // more blocks than samples: never converged
  const BlockingResult b = blocking_analysis(x, opts);
  EXPECT_FALSE(b.converged);
  EXPECT_TRUE(std::isfinite(b.error));
}

}  // namespace
}  // namespace sphero
