// summarize(): the task's averages and errors from the sampled series.
#include <gtest/gtest.h>

#include <cmath>

#include "ar1.hpp"
#include "sample_stats.hpp"
#include "sphero/geometry/shape.hpp"
#include "sphero/measure/sampler.hpp"
#include "sphero/measure/stress.hpp"
#include "sphero/run/summary.hpp"
#include "sphero/stats/block_average.hpp"

namespace sphero {
namespace {

// A series with every column: stress components AR(1) noise around fixed means, the rest noise.
SampleSeries synthetic(std::size_t n, test::Rng& rng, double nan_every = 0) {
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

TEST(Summary, MeansAndRheologyComeFromTheAveragedTensor) {
  test::Rng rng(11);
  const std::size_t n = 1 << 15;
  const SampleSeries s = synthetic(n, rng);
  const double gdot = 1e-3;
  const Summary sum = summarize(s, gdot);
  // Every column but strain and the director has its mean, equal to the plain mean (blocking does
  // not move it).
  for (const auto& name : s.names()) {
    if (name == "strain" || name == "theta2") {
      EXPECT_EQ(sum.count("mean/" + name), 0u);
      continue;
    }
    ASSERT_EQ(sum.count("mean/" + name), 1u) << name;
    EXPECT_NEAR(sum.at("mean/" + name).value, test::sample_mean(s.column(name)), 1e-12) << name;
  }
  // Rheology of the averaged total tensor (the jackknife value is f of the full means).
  const Tensor2 t{test::sample_mean(s.column("pxx_el")) + test::sample_mean(s.column("pxx_dis")),
                  test::sample_mean(s.column("pxy_el")) + test::sample_mean(s.column("pxy_dis")),
                  test::sample_mean(s.column("pyx_el")) + test::sample_mean(s.column("pyx_dis")),
                  test::sample_mean(s.column("pyy_el")) + test::sample_mean(s.column("pyy_dis"))};
  const Rheology h = rheology(t, gdot);
  EXPECT_NEAR(sum.at("p").value, h.p, 1e-12);
  EXPECT_NEAR(sum.at("sigma").value, h.sigma, 1e-12);
  EXPECT_NEAR(sum.at("sigma_xy").value, h.sigma_xy, 1e-12);
  EXPECT_NEAR(sum.at("theta_minus").value, h.theta_minus_deg, 1e-9);
  EXPECT_NEAR(sum.at("mu").value, h.mu, 1e-12);
  EXPECT_NEAR(sum.at("J").value, h.J, 1e-12);
  EXPECT_NEAR(sum.at("eta_p").value, h.eta_p, 1e-9);
  // Pressure parts.
  EXPECT_NEAR(sum.at("p_el").value,
              0.5 * (test::sample_mean(s.column("pxx_el")) + test::sample_mean(s.column("pyy_el"))),
              1e-12);
  EXPECT_NEAR(
      sum.at("p_dis").value,
      0.5 * (test::sample_mean(s.column("pxx_dis")) + test::sample_mean(s.column("pyy_dis"))),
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
  test::Rng rng(12);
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

// The same stress series in two frames, rotated by phi: theta_minus moves by phi (mod 180 deg) and
// its jackknife error stays that of the fluctuating principal direction. With the mean direction
// at the 0/180 fold (phi = 0 below) the replicas fall on both sides of it.
TEST(Summary, StochasticThetaMinusErrorDoesNotDependOnWhereTheAngleFolds) {
  test::Rng rng(17);
  const std::size_t n = 1 << 14;
  const std::vector<double> a = test::ar1(n, 0.8, rng), b = test::ar1(n, 0.8, rng);
  std::vector<double> c = test::ar1(n, 0.8, rng);
  const double c_mean = test::sample_mean(c);
  for (double& v : c) v -= c_mean;  // the mean direction on the fold itself
  const auto series = [&](double phi) {
    SampleSeries s(Sampler::columns());
    std::vector<double> row(s.names().size(), 0.0);
    for (std::size_t t = 0; t < n; ++t) {
      // Principal stresses 1.2 +- 0.05 and 0.8, minimal-stress axis fluctuating about x by ~1 deg.
      const double lmin = 0.8 + 0.05 * a[t], lmax = 1.2 + 0.05 * b[t], psi = 0.02 * c[t];
      // Symmetric tensor with its eigenvector of lmin at angle psi + phi.
      const double th = psi + phi;
      const double ux = std::cos(th), uy = std::sin(th);
      const double pxx = lmin * ux * ux + lmax * uy * uy, pyy = lmin * uy * uy + lmax * ux * ux;
      const double pxy = (lmin - lmax) * ux * uy;
      row[s.index("pxx_el")] = pxx, row[s.index("pyy_el")] = pyy;
      row[s.index("pxy_el")] = pxy, row[s.index("pyx_el")] = pxy;
      s.append(row);
    }
    return summarize(s, 1e-3).at("theta_minus");
  };
  const Estimate at_fold = series(0.0), away = series(0.25 * kPi);
  // theta_minus near the fold (0 or 180), and 45 deg away from it in the rotated frame.
  EXPECT_LT(std::min(at_fold.value, 180.0 - at_fold.value), 1.0) << at_fold.value;
  EXPECT_GE(at_fold.value, 0.0);
  EXPECT_LT(at_fold.value, 180.0);
  const double moved = std::remainder(away.value - at_fold.value, 180.0);
  EXPECT_NEAR(std::abs(moved), 45.0, 1e-9);
  // To first order theta_minus moves with psi alone: its error is the blocking error of the mean
  // of psi in degrees, in either frame (the frames differ in the block size chosen from the
  // components). 25%: about three standard deviations of an error estimated from ~100 blocks,
  // with room for the other block size. Replicas left wrapped at the fold would give an error of
  // hundreds of deg.
  std::vector<double> psi_deg(n);
  for (std::size_t t = 0; t < n; ++t) psi_deg[t] = 0.02 * c[t] * 180.0 / kPi;
  const double want = blocking_analysis(psi_deg).error;
  EXPECT_NEAR(at_fold.error, want, 0.25 * want) << at_fold.error << " vs " << want;
  EXPECT_NEAR(away.error, want, 0.25 * want) << away.error << " vs " << want;
}

TEST(Summary, StochasticDirectorIsThatOfTheAveragedOrderTensorEvenAtItsFold) {
  // Rods along y, their director fluctuating by ~1 deg about 90 deg, i.e. on the fold of
  // [-90, 90): the per-sample directors jump between -90 and +90 and their plain mean is ~0.
  test::Rng rng(23);
  const std::size_t n = 1 << 14;
  std::vector<double> noise = test::ar1(n, 0.8, rng);
  const double m = test::sample_mean(noise);
  for (double& v : noise) v -= m;
  SampleSeries s(Sampler::columns());
  std::vector<double> row(s.names().size(), 0.0);
  std::vector<double> deg(n);
  for (std::size_t t = 0; t < n; ++t) {
    const double th = 0.5 * kPi + 0.02 * noise[t];
    deg[t] = 0.02 * noise[t] * 180.0 / kPi;
    row[s.index("cos2")] = 0.7 * std::cos(2 * th);
    row[s.index("sin2")] = 0.7 * std::sin(2 * th);
    row[s.index("theta2")] = th >= 0.5 * kPi ? th - kPi : th;
    s.append(row);
  }
  const Summary sum = summarize(s, 1e-3);
  EXPECT_EQ(sum.count("mean/theta2"), 0u);
  const Estimate e = sum.at("theta2");
  EXPECT_GE(e.value, -90.0);
  EXPECT_LT(e.value, 90.0);
  EXPECT_GT(std::abs(e.value), 89.9) << e.value;
  const double want = blocking_analysis(deg).error;
  EXPECT_NEAR(e.error, want, 0.25 * want) << e.error << " vs " << want;
}

TEST(Summary, TooShortARunIsFlaggedNotConverged) {
  test::Rng rng(13);
  const Summary sum = summarize(synthetic(64, rng), 1e-3);
  EXPECT_FALSE(sum.at("p").converged);
  EXPECT_FALSE(sum.at("mean/energy").converged);
}

}  // namespace
}  // namespace sphero
