// summarize(): the task's averages and errors from the sampled series.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ar1.hpp"
#include "sphero/measure/sampler.hpp"
#include "sphero/measure/stress.hpp"
#include "sphero/run/summary.hpp"
#include "sphero/stats/block_average.hpp"

namespace sphero {
namespace {

// A series with every column: stress components AR(1) noise around fixed means, the rest noise.
SampleSeries synthetic(std::size_t n, std::mt19937_64& rng, double nan_every = 0) {
  SampleSeries s(Sampler::columns());
  const std::vector<std::string>& names = s.names();
  std::vector<std::vector<double>> cols(names.size());
  for (std::size_t k = 0; k < names.size(); ++k) cols[k] = test::ar1(n, 0.8, rng);
  const auto scale = [&](const std::string& name, double mean, double amp) {
    auto& c = cols[s.index(name)];
    for (double& v : c) v = mean + amp * v;
  };
  scale("pxx_el", 2.0, 0.1);
  scale("pyy_el", 1.6, 0.1);
  scale("pxy_el", -0.7, 0.05);
  scale("pyx_el", -0.5, 0.05);
  scale("pxx_dis", 0.01, 0.001);
  scale("pyy_dis", -0.01, 0.001);
  scale("pxy_dis", -0.1, 0.001);
  scale("pyx_dis", -0.3, 0.001);
  if (nan_every > 0)
    for (std::size_t t = 0; t < n; t += std::size_t(nan_every))
      cols[s.index("min_r_over_d")][t] = std::nan("");
  std::vector<double> row(names.size());
  for (std::size_t t = 0; t < n; ++t) {
    for (std::size_t k = 0; k < names.size(); ++k) row[k] = cols[k][t];
    s.append(row);
  }
  return s;
}

double mean(const std::vector<double>& v) {
  double m = 0;
  for (double x : v) m += x;
  return m / double(v.size());
}

TEST(Summary, MeansAndRheologyComeFromTheAveragedTensor) {
  std::mt19937_64 rng(11);
  const std::size_t n = 1 << 15;
  const SampleSeries s = synthetic(n, rng);
  const double gdot = 1e-3;
  const Summary sum = summarize(s, gdot);
  // Every column but strain has its mean, equal to the plain mean (blocking does not move it).
  for (const auto& name : s.names()) {
    if (name == "strain") {
      EXPECT_EQ(sum.count("mean/strain"), 0u);
      continue;
    }
    ASSERT_EQ(sum.count("mean/" + name), 1u) << name;
    EXPECT_NEAR(sum.at("mean/" + name).value, mean(s.column(name)), 1e-12) << name;
  }
  // Rheology of the averaged total tensor (the jackknife value is f of the full means).
  const Tensor2 t{mean(s.column("pxx_el")) + mean(s.column("pxx_dis")),
                  mean(s.column("pxy_el")) + mean(s.column("pxy_dis")),
                  mean(s.column("pyx_el")) + mean(s.column("pyx_dis")),
                  mean(s.column("pyy_el")) + mean(s.column("pyy_dis"))};
  const Rheology h = rheology(t, gdot);
  EXPECT_NEAR(sum.at("p").value, h.p, 1e-12);
  EXPECT_NEAR(sum.at("sigma").value, h.sigma, 1e-12);
  EXPECT_NEAR(sum.at("sigma_xy").value, h.sigma_xy, 1e-12);
  EXPECT_NEAR(sum.at("theta_minus").value, h.theta_minus_deg, 1e-9);
  EXPECT_NEAR(sum.at("mu").value, h.mu, 1e-12);
  EXPECT_NEAR(sum.at("J").value, h.J, 1e-12);
  EXPECT_NEAR(sum.at("eta_p").value, h.eta_p, 1e-9);
  // Pressure parts.
  EXPECT_NEAR(sum.at("p_el").value, 0.5 * (mean(s.column("pxx_el")) + mean(s.column("pyy_el"))),
              1e-12);
  EXPECT_NEAR(sum.at("p_dis").value, 0.5 * (mean(s.column("pxx_dis")) + mean(s.column("pyy_dis"))),
              1e-12);
  // p is linear in the tensor: its jackknife error is close to the blocking error of
  // (pxx + pyy)/2 (same blocks up to the block-size choice: 25% allows the level difference).
  std::vector<double> pp(n);
  for (std::size_t k = 0; k < n; ++k)
    pp[k] = 0.5 * (s.column("pxx_el")[k] + s.column("pxx_dis")[k] + s.column("pyy_el")[k] +
                   s.column("pyy_dis")[k]);
  const BlockingResult b = blocking_analysis(pp);
  EXPECT_NEAR(sum.at("p").error, b.error, 0.25 * b.error);
  EXPECT_TRUE(sum.at("p").converged);
  EXPECT_EQ(sum.at("p").samples, (long long)n);
}

TEST(Summary, UndefinedSamplesAreLeftOutAndCounted) {
  std::mt19937_64 rng(12);
  const std::size_t n = 4096;
  const SampleSeries s = synthetic(n, rng, 4);  // every 4th min_r_over_d is NaN
  const Estimate e = summarize(s, 1e-3).at("mean/min_r_over_d");
  EXPECT_EQ(e.samples, (long long)(n - n / 4));
  EXPECT_TRUE(std::isfinite(e.value));
  double m = 0;
  for (double v : s.column("min_r_over_d"))
    if (std::isfinite(v)) m += v;
  EXPECT_NEAR(e.value, m / double(n - n / 4), 1e-12);
}

TEST(Summary, TooShortARunIsFlaggedNotConverged) {
  std::mt19937_64 rng(13);
  const Summary sum = summarize(synthetic(64, rng), 1e-3);
  EXPECT_FALSE(sum.at("p").converged);
  EXPECT_FALSE(sum.at("mean/energy").converged);
}

}  // namespace
}  // namespace sphero
