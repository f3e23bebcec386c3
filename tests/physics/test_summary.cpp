// summarize(): the task's averages and errors from the sampled series.
#include <gtest/gtest.h>

#include <cmath>

#include "ar1.hpp"
#include "sample_stats.hpp"
#include "sphero/geometry/shape.hpp"
#include "sphero/measure/sampler.hpp"
#include "sphero/measure/stress.hpp"
#include "sphero/run/summary.hpp"
#include "sphero/stats/autocorrelation.hpp"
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
  for (std::size_t t = 0; t < n; ++t) cols[s.index("strain")][t] = 20.0 + 0.01 * double(t);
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

// tau_int in strain, n_eff and strain_needed of a mean, from the series' sample spacing (0.01).
TEST(Summary, TauIntInStrainAndEffectiveSamples) {
  test::Rng rng(19);
  const std::size_t n = 1 << 14;
  const Summary sum = summarize(synthetic(n, rng), 1e-3);
  const Estimate& e = sum.at("mean/energy");  // AR(1), rho 0.8: tau_int 4.5 samples
  EXPECT_NEAR(e.tau_int / (0.01 * test::ar1_tau_int(0.8)), 1.0, 0.15);
  EXPECT_NEAR(e.n_eff, double(n) / (2 * e.tau_int / 0.01), 1e-6 * e.n_eff);
  EXPECT_GT(e.tau_int_error, 0.0);
  EXPECT_LT(e.tau_int_error, 0.2 * e.tau_int);
  EXPECT_TRUE(e.converged);
  // The sampled strain at which n_eff reaches the threshold, here well inside the run.
  EXPECT_NEAR(e.strain_needed, SummaryOptions{}.min_n_eff * 2 * e.tau_int, 1e-9);
  EXPECT_LT(e.strain_needed, 0.01 * double(n));
}

// Direct checks of the rule on made-up estimator outputs.
TEST(ErrorRule, LargerErrorAgreementWindowAndEffectiveSamples) {
  GammaResult g;
  g.num_samples = 10000, g.variance = 4.0, g.error = 0.05, g.error_uncertainty = 0.004;
  g.tau_int = 3.125, g.tau_int_error = 0.3, g.window = 20, g.window_found = true;
  test::Rng rng(2);
  const std::vector<double> steady = test::ar1(10000, 0.0, rng);
  SummaryOptions o;
  Estimate e;
  // Blocking a little larger, within the combined uncertainty: its error is taken.
  apply_error_rule(e, 0.052, 0.003, g, steady, 0.01, o);
  EXPECT_EQ(e.error, 0.052);
  EXPECT_NEAR(e.n_eff, 4.0 / (0.052 * 0.052), 1e-9);
  EXPECT_NEAR(e.tau_int, 0.5 * 10000 / e.n_eff * 0.01, 1e-12);
  EXPECT_NEAR(e.tau_int_error, 2 * e.tau_int * 0.003 / 0.052, 1e-12);
  EXPECT_TRUE(e.converged);
  EXPECT_NEAR(e.strain_needed, o.min_n_eff * 2 * (e.tau_int / 0.01) * 0.01, 1e-12);
  // Gamma larger: its error and its tau_int error (in strain).
  apply_error_rule(e, 0.049, 0.003, g, steady, 0.01, o);
  EXPECT_EQ(e.error, 0.05);
  EXPECT_EQ(e.error_blocking, 0.049);  // both kept for diagnostics
  EXPECT_EQ(e.error_gamma, 0.05);
  EXPECT_NEAR(e.tau_int, 3.125 * 0.01, 1e-12);
  EXPECT_NEAR(e.tau_int_error, 0.3 * 0.01, 1e-12);
  EXPECT_TRUE(e.converged);
  // Disagreement beyond 2 combined sigmas (2 * 0.005 = 0.01): not converged, the larger error,
  // and at least twice the run asked for.
  apply_error_rule(e, 0.0615, 0.003, g, steady, 0.01, o);
  EXPECT_EQ(e.error, 0.0615);
  EXPECT_FALSE(e.converged);
  EXPECT_GE(e.strain_needed, 2 * 10000 * 0.01);
  apply_error_rule(e, 0.0385, 0.003, g, steady, 0.01, o);
  EXPECT_FALSE(e.converged);
  // Too few effective samples: n_eff = 4 / 0.05^2 = 1600; a threshold above it unsets the flag
  // and asks for the run at which it would be reached.
  SummaryOptions strict;
  strict.min_n_eff = 3200;
  apply_error_rule(e, 0.05, 0.003, g, steady, 0.01, strict);
  EXPECT_FALSE(e.converged);
  EXPECT_NEAR(e.strain_needed, 2 * 10000 * 0.01, 1e-9);
  // No window found.
  GammaResult nowin = g;
  nowin.window_found = false;
  apply_error_rule(e, 0.05, 0.003, nowin, steady, 0.01, o);
  EXPECT_FALSE(e.converged);
  // A drifting run (a step between its halves of 20 errors) is not converged.
  std::vector<double> step = steady;
  for (std::size_t i = 5000; i < step.size(); ++i) step[i] += 1.0;
  apply_error_rule(e, 0.05, 0.003, g, step, 0.01, o);
  EXPECT_FALSE(e.converged);
  // Unknown spacing: tau_int and strain_needed NaN, n_eff and the flag as before.
  apply_error_rule(e, 0.05, 0.003, g, steady, std::nan(""), o);
  EXPECT_TRUE(std::isnan(e.tau_int));
  EXPECT_TRUE(std::isnan(e.strain_needed));
  EXPECT_NEAR(e.n_eff, 1600, 1e-9);
  EXPECT_TRUE(e.converged);
  // No Gamma result (n < 2): the blocking error, not converged.
  apply_error_rule(e, 0.05, 0.003, GammaResult{}, steady, 0.01, o);
  EXPECT_FALSE(e.converged);
  EXPECT_EQ(e.error, 0.05);
  EXPECT_EQ(e.error_blocking, 0.05);
  EXPECT_TRUE(std::isnan(e.error_gamma));
}

TEST(ErrorRule, DriftStatisticIsChiSquaredWithPiecesLessOneDegrees) {
  for (const DriftTest& t : kDriftTests) {
    test::Rng rng(3);
    double sum = 0;
    int above = 0;
    const int reps = 400;
    for (int k = 0; k < reps; ++k) {
      const std::vector<double> x = test::ar1(1024, 0.0, rng);
      const double chi2 = drift_chi2(x, 1.0 / std::sqrt(1024.0), t.pieces);
      sum += chi2;
      above += chi2 >= t.chi2;
    }
    const double dof = double(t.pieces - 1);
    EXPECT_NEAR(sum / reps, dof, 4 * std::sqrt(2 * dof / reps)) << t.pieces;
    EXPECT_LE(above, 12) << t.pieces;  // 1% expected: 4 of 400
    EXPECT_EQ(drift_chi2(std::vector<double>(t.pieces - 1, 1.0), 1.0, t.pieces), 0.0);
    EXPECT_EQ(drift_chi2(std::vector<double>(64, 1.0), 0.0, t.pieces), 0.0);
  }
}

// A mean's estimate as summarize makes it (blocking, Gamma method, rule) for a plain series.
Estimate estimate_of(const std::vector<double>& x, const SummaryOptions& o = SummaryOptions{}) {
  Estimate e;
  const BlockingResult b = blocking_analysis(x);
  e.value = b.mean;
  apply_error_rule(e, b.error, b.error_uncertainty, gamma_analysis(x), x, 1.0, o);
  return e;
}

TEST(ErrorRule, SummarizeUsesThisRuleForMeans) {
  test::Rng rng(4);
  const SampleSeries s = synthetic(4096, rng);
  const Summary sum = summarize(s, 1e-3);
  for (const char* c : {"energy", "z_pairs", "spin"}) {
    const Estimate a = sum.at(std::string("mean/") + c), b = estimate_of(s.column(c));
    EXPECT_EQ(a.error, b.error) << c;
    EXPECT_EQ(a.converged, b.converged) << c;
    EXPECT_EQ(a.n_eff, b.n_eff) << c;
  }
}

// Two time scales, a fast AR(1) plus a slow one of weight w, whose exact error of the mean is
// known (test::two_scale_mean_variance). Over seeds: where the flag is set the reported error is
// the exact one to within 20% on average, and the spread of the means over seeds matches the
// reported errors; where the run is too short to resolve the slow mode the flag stays unset.
struct TwoScale {
  double rho_fast, rho_slow, w;
  std::size_t n;
};

struct Outcome {
  int flagged = 0;
  double mean_ratio_flagged = 0;  // <reported / exact> over flagged seeds
  double spread_over_error = 0;   // sd of the means / rms reported error, all seeds
};

Outcome over_seeds(const TwoScale& c, int seeds, std::uint64_t seed0,
                   const SummaryOptions& options = SummaryOptions{}) {
  test::Rng rng(seed0);
  const double exact = std::sqrt(test::two_scale_mean_variance(c.n, c.rho_fast, c.rho_slow, c.w));
  Outcome out;
  std::vector<double> means;
  double err2 = 0;
  for (int k = 0; k < seeds; ++k) {
    const Estimate e = estimate_of(test::two_scale(c.n, c.rho_fast, c.rho_slow, c.w, rng), options);
    means.push_back(e.value);
    err2 += e.error * e.error;
    if (e.converged) {
      ++out.flagged;
      out.mean_ratio_flagged += e.error / exact;
    }
  }
  if (out.flagged) out.mean_ratio_flagged /= out.flagged;
  double m = 0, v = 0;
  for (double x : means) m += x;
  m /= seeds;
  for (double x : means) v += (x - m) * (x - m);
  out.spread_over_error = std::sqrt(v / (seeds - 1)) / std::sqrt(err2 / seeds);
  return out;
}

TEST(ErrorRule, TwoTimeScalesResolvedFlagSetErrorWithin20Percent) {
  // Half the weight in a mode of tau 50 samples; a fifth in one of tau 100 (tau_exp 5 tau_int:
  // the Gamma window cuts its tail, blocking sees it): n = 2^15, true n_eff 640 and 780.
  for (const TwoScale c : {TwoScale{0.5, 0.98, 0.5, 1 << 15}, TwoScale{0.5, 0.99, 0.2, 1 << 15}}) {
    const Outcome o = over_seeds(c, 32, 41);
    EXPECT_GE(o.flagged, 26) << c.rho_slow;
    EXPECT_NEAR(o.mean_ratio_flagged, 1.0, 0.2) << c.rho_slow;
    // 32 seeds: the spread is itself uncertain by ~13%; 0.8-1.25 widened by that.
    EXPECT_GT(o.spread_over_error, 0.8 * 0.8) << c.rho_slow;
    EXPECT_LT(o.spread_over_error, 1.25 * 1.2) << c.rho_slow;
  }
}

TEST(ErrorRule, TwoTimeScalesUnresolvedFlagUnset) {
  // A slow mode of tau 1000 samples with 30% of the weight in runs of 4 and 8 slow times (true
  // n_eff 9 and 15): the reported error is 3-5 times too small, so the flag must be off.
  // Set in at most 15 of 100 seeds (runs whose slow part happens to look fast).
  // Documented limit: a run of 1-2 slow times shows the slow part as a constant offset, which no
  // estimator from the one run can see (flag set in ~40%): only the spread between seeds does.
  for (const std::size_t n : {std::size_t(4096), std::size_t(8192)}) {
    const Outcome o = over_seeds(TwoScale{0.5, 0.999, 0.3, n}, 100, 43);
    EXPECT_LE(o.flagged, 15) << n;
  }
  // Half the threshold would not do (part of its calibration, README): the flag then comes on
  // in a quarter of these runs (measured 24 and 30 of 100).
  SummaryOptions half;
  half.min_n_eff = 0.5 * SummaryOptions{}.min_n_eff;
  const Outcome o = over_seeds(TwoScale{0.5, 0.999, 0.3, 4096}, 100, 43, half);
  EXPECT_GE(o.flagged, 20);
}

TEST(Summary, TooShortARunIsFlaggedNotConverged) {
  test::Rng rng(13);
  const Summary sum = summarize(synthetic(64, rng), 1e-3);
  EXPECT_FALSE(sum.at("p").converged);
  EXPECT_FALSE(sum.at("mean/energy").converged);
}

}  // namespace
}  // namespace sphero
