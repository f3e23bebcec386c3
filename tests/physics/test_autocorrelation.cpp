// The Gamma method (autocorrelation.hpp) on series whose autocorrelation is known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "ar1.hpp"
#include "rng.hpp"
#include "sphero/stats/autocorrelation.hpp"
#include "sphero/stats/jackknife.hpp"

namespace sphero {
namespace {

double mean_of(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}
double sd_of(const std::vector<double>& v) {
  const double m = mean_of(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / double(v.size() - 1));
}

TEST(Autocovariance, FftEqualsDirectSums) {
  test::Rng rng(3);
  for (const std::size_t n : {1u, 2u, 7u, 64u, 1000u, 1025u}) {
    std::vector<double> x = test::ar1(n, 0.7, rng);
    for (double& v : x) v += 5.0;
    const std::size_t lags = n - 1;
    const std::vector<double> g = autocovariance(x.data(), n, lags);
    ASSERT_EQ(g.size(), lags + 1);
    const double m = mean_of(x);
    for (std::size_t t = 0; t <= lags; ++t) {
      double s = 0;
      for (std::size_t i = 0; i + t < n; ++i) s += (x[i] - m) * (x[i + t] - m);
      s /= double(n - t);
      EXPECT_NEAR(g[t], s, 1e-12 * (1 + std::fabs(g[0]))) << "n " << n << " t " << t;
    }
  }
  EXPECT_THROW(autocovariance(nullptr, 3, 1), std::invalid_argument);
  const std::vector<double> x{1, 2, 3};
  EXPECT_THROW(autocovariance(x.data(), 3, 3), std::invalid_argument);
}

TEST(GammaMethod, WhiteNoiseHasTauOneHalf) {
  test::Rng rng(5);
  std::vector<double> taus, ratio;
  for (int k = 0; k < 100; ++k) {
    const std::vector<double> x = test::ar1(4096, 0.0, rng);
    const GammaResult r = gamma_analysis(x);
    ASSERT_TRUE(r.window_found);
    EXPECT_LE(r.window, 5u);  // stops right away: the first lags are noise
    taus.push_back(r.tau_int);
    ratio.push_back(r.error / (1.0 / std::sqrt(4096.0)));
  }
  EXPECT_NEAR(mean_of(taus), 0.5, 0.02);
  EXPECT_NEAR(mean_of(ratio), 1.0, 0.02);
}

// AR(1) of known tau_int: tau_int unbiased to a few percent, its spread over seeds as eq. (42)
// says, and the error of the mean as the exact one.
TEST(GammaMethod, Ar1TauIntErrorAndItsUncertainty) {
  for (const double rho : {0.5, 0.9, 0.98}) {
    test::Rng rng(17);
    const std::size_t n = 1 << 13;
    const double tau = test::ar1_tau_int(rho);
    const double exact = std::sqrt(test::ar1_mean_variance(n, rho));
    std::vector<double> taus, dtaus, errs, derrs, means;
    for (int k = 0; k < 120; ++k) {
      const std::vector<double> x = test::ar1(n, rho, rng);
      const GammaResult r = gamma_analysis(x);
      ASSERT_TRUE(r.window_found) << rho;
      taus.push_back(r.tau_int), dtaus.push_back(r.tau_int_error);
      errs.push_back(r.error), derrs.push_back(r.error_uncertainty);
      means.push_back(r.mean);
    }
    EXPECT_NEAR(mean_of(taus) / tau, 1.0, 0.05) << rho;
    EXPECT_NEAR(mean_of(errs) / exact, 1.0, 0.04) << rho;
    // Spread of the 120 means: the exact error (sd of 120 values is good to ~7%).
    EXPECT_NEAR(sd_of(means) / exact, 1.0, 0.15) << rho;
    // Eq. (42) and the error of the error against their spread over seeds.
    EXPECT_NEAR(sd_of(taus) / mean_of(dtaus), 1.0, 0.25) << rho;
    EXPECT_NEAR(sd_of(errs) / mean_of(derrs), 1.0, 0.3) << rho;
  }
}

// Two time scales, the slow one carrying half the weight (tau_exp = 2 tau_int), resolved
// (n ~ 300 slow times): the exact error to a few percent.
TEST(GammaMethod, TwoTimeScalesResolved) {
  test::Rng rng(23);
  const std::size_t n = 1 << 14;
  const double rf = 0.5, rs = 0.98, w = 0.5;
  const double exact = std::sqrt(test::two_scale_mean_variance(n, rf, rs, w));
  const double tau = (1 - w) * test::ar1_tau_int(rf) + w * test::ar1_tau_int(rs);
  std::vector<double> errs, taus;
  for (int k = 0; k < 100; ++k) {
    const GammaResult r = gamma_analysis(test::two_scale(n, rf, rs, w, rng));
    errs.push_back(r.error), taus.push_back(r.tau_int);
  }
  EXPECT_NEAR(mean_of(errs) / exact, 1.0, 0.06);
  EXPECT_NEAR(mean_of(taus) / tau, 1.0, 0.1);
}

// With a fifth of the weight in a mode 5 tau_int slow, S = 1.5 cuts the window before the slow
// tail has decayed: error ~ 20% low (the method's known limit for tau_exp >> tau_int).
TEST(GammaMethod, SlowTailBeyondTheWindowIsCut) {
  test::Rng rng(23);
  const std::size_t n = 1 << 15;
  const double rf = 0.5, rs = 0.99, w = 0.2;
  const double exact = std::sqrt(test::two_scale_mean_variance(n, rf, rs, w));
  std::vector<double> errs;
  for (int k = 0; k < 50; ++k)
    errs.push_back(gamma_analysis(test::two_scale(n, rf, rs, w, rng)).error);
  EXPECT_LT(mean_of(errs) / exact, 0.9);
  EXPECT_GT(mean_of(errs) / exact, 0.7);
}

// A slow mode of small weight below the noise of Gamma(t) is cut off: the error is low. This is
// the documented limit, which the comparison with blocking in summarize() is there to catch.
TEST(GammaMethod, SmallSlowModeBelowTheNoiseIsMissed) {
  test::Rng rng(29);
  const std::size_t n = 1 << 13;
  const double rf = 0.5, rs = 0.999, w = 0.03;
  const double exact = std::sqrt(test::two_scale_mean_variance(n, rf, rs, w));
  std::vector<double> errs;
  for (int k = 0; k < 50; ++k)
    errs.push_back(gamma_analysis(test::two_scale(n, rf, rs, w, rng)).error);
  EXPECT_LT(mean_of(errs) / exact, 0.8);
}

TEST(GammaMethod, EdgeCases) {
  EXPECT_TRUE(std::isnan(gamma_analysis(std::vector<double>{}).mean));
  const GammaResult one = gamma_analysis(std::vector<double>{2.5});
  EXPECT_EQ(one.mean, 2.5);
  EXPECT_TRUE(std::isnan(one.error));
  const GammaResult flat = gamma_analysis(std::vector<double>(100, 3.0));
  EXPECT_EQ(flat.mean, 3.0);
  EXPECT_EQ(flat.error, 0.0);
  EXPECT_EQ(flat.tau_int, 0.5);
  const GammaResult bad = gamma_analysis(std::vector<double>{1.0, std::nan(""), 2.0});
  EXPECT_TRUE(std::isnan(bad.mean));
  EXPECT_TRUE(std::isnan(bad.error));
  // A window that may not exceed 2 on a strongly correlated series: not found, W = 2.
  test::Rng rng(1);
  const GammaResult capped = gamma_analysis(test::ar1(1000, 0.99, rng), GammaOptions{1.5, 2});
  EXPECT_FALSE(capped.window_found);
  EXPECT_EQ(capped.window, 2u);
  EXPECT_THROW(gamma_analysis(nullptr, 4), std::invalid_argument);
  EXPECT_THROW(gamma_analysis(std::vector<double>{1, 2}, GammaOptions{0.0, 0}),
               std::invalid_argument);
}

// Linearisation: a linear f gives the linear combination of the deviations exactly; for a ratio
// the Gamma error of the linearised series agrees with the block jackknife.
TEST(Linearisation, LinearExactRatioAgreesWithJackknife) {
  test::Rng rng(31);
  const std::size_t n = 1 << 14;
  std::vector<double> a = test::ar1(n, 0.8, rng), b = test::ar1(n, 0.9, rng);
  for (double& v : a) v = 3 + 0.2 * v;
  for (double& v : b) v = 2 + 0.1 * v;
  const auto lin = linearised_series({a, b}, [](const std::vector<double>& m) {
    return std::vector<double>{2 * m[0] - 3 * m[1], m[0] / m[1]};
  });
  ASSERT_EQ(lin.size(), 2u);
  const double ma = mean_of(a), mb = mean_of(b);
  for (std::size_t i = 0; i < n; i += 97)
    EXPECT_NEAR(lin[0][i], 2 * (a[i] - ma) - 3 * (b[i] - mb), 1e-9);
  const GammaResult g = gamma_analysis(lin[1]);
  const JackknifeResult jk =
      jackknife({a, b}, NumBlocks{64}, [](const std::vector<double>& m) { return m[0] / m[1]; });
  EXPECT_NEAR(g.error / jk.error, 1.0, 0.25);
  EXPECT_THROW(linearised_series({}, [](const std::vector<double>& m) { return m; }),
               std::invalid_argument);
  const std::vector<double> shorter(10, 1.0);
  EXPECT_THROW(linearised_series({a, shorter}, [](const std::vector<double>& m) { return m; }),
               std::invalid_argument);
}

}  // namespace
}  // namespace sphero
