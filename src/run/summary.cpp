#include "sphero/run/summary.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "sphero/geometry/shape.hpp"
#include "sphero/measure/stress.hpp"
#include "sphero/stats/autocorrelation.hpp"
#include "sphero/stats/block_average.hpp"
#include "sphero/stats/jackknife.hpp"

namespace sphero {

double drift_chi2(const std::vector<double>& x, double error, std::size_t pieces) {
  const std::size_t len = pieces ? x.size() / pieces : 0;
  if (len == 0 || !(error > 0)) return 0.0;
  std::vector<double> m(pieces, 0.0);
  double all = 0;
  for (std::size_t q = 0; q < pieces; ++q) {
    for (std::size_t i = q * len; i < (q + 1) * len; ++i) m[q] += x[i];
    m[q] /= double(len);
    all += m[q];
  }
  all /= double(pieces);
  double chi2 = 0;
  for (const double v : m) chi2 += (v - all) * (v - all);
  return chi2 / (double(pieces) * error * error);
}

void apply_error_rule(Estimate& e, double blocking_error, double blocking_uncertainty,
                      const GammaResult& gamma, const std::vector<double>& series, double spacing,
                      const SummaryOptions& options) {
  const double nan = std::nan("");
  e.tau_int = e.tau_int_error = e.n_eff = e.strain_needed = nan;
  e.converged = false;
  const double eb = blocking_error, eg = gamma.error;
  e.error_blocking = eb;
  e.error_gamma = gamma.num_samples >= 2 ? eg : nan;  // GammaResult{} holds zeros
  if (!std::isfinite(eg) || !std::isfinite(gamma.variance)) {
    e.error = std::isfinite(eb) ? eb : nan;
    return;
  }
  const bool use_blocking = std::isfinite(eb) && eb > eg;
  e.error = use_blocking ? eb : eg;
  const double n = double(gamma.num_samples);
  const bool have_spacing = std::isfinite(spacing) && spacing > 0;
  const double to_strain = have_spacing ? spacing : nan;
  bool agree = true;
  if (std::isfinite(eb)) {
    const double db = std::isfinite(blocking_uncertainty) ? blocking_uncertainty : 0.0;
    const double dg = gamma.error_uncertainty;
    agree = std::fabs(eb - eg) <= options.agreement_sigmas * std::sqrt(db * db + dg * dg);
  }
  if (!(e.error > 0) || !(gamma.variance > 0)) {  // constant series: exact
    e.n_eff = n;
    e.tau_int = 0.5 * to_strain;
    e.tau_int_error = 0;
    e.converged = agree;
    e.strain_needed = options.min_n_eff * to_strain;
    return;
  }
  e.n_eff = gamma.variance / (e.error * e.error);
  const double tau_samples = 0.5 * n / e.n_eff;
  e.tau_int = tau_samples * to_strain;
  // Gamma's own error is in samples: tau_samples equals gamma.tau_int when its error is used.
  e.tau_int_error =
      use_blocking ? 2 * e.tau_int * blocking_uncertainty / eb : gamma.tau_int_error * to_strain;
  bool steady = true;
  for (const DriftTest& t : kDriftTests)
    steady = steady && drift_chi2(series, e.error, t.pieces) < t.chi2;
  e.converged = gamma.window_found && agree && steady && e.n_eff >= options.min_n_eff;
  e.strain_needed = options.min_n_eff * 2 * tau_samples * to_strain;
  if (!gamma.window_found || !agree || !steady)
    e.strain_needed = std::max(e.strain_needed, 2 * n * to_strain);
}

namespace {

// Undefined samples (NaN: e.g. min_r_over_d with no contact) are left out and counted.
Estimate mean_of(const std::vector<double>& x, double spacing, const SummaryOptions& o) {
  std::vector<double> finite;
  finite.reserve(x.size());
  for (const double v : x)
    if (std::isfinite(v)) finite.push_back(v);
  Estimate e;
  e.samples = (long long)finite.size();
  if (finite.empty()) {
    e.value = e.error = std::nan("");
    return e;
  }
  const BlockingResult b = blocking_analysis(finite);
  e.value = b.mean;
  e.block_size = (long long)b.block_size;
  apply_error_rule(e, b.error, b.error_uncertainty, gamma_analysis(finite), finite, spacing, o);
  return e;
}

std::vector<double> combine(const std::vector<double>& a, const std::vector<double>& b, double ka,
                            double kb) {
  std::vector<double> out(a.size());
  for (std::size_t k = 0; k < a.size(); ++k) out[k] = ka * a[k] + kb * b[k];
  return out;
}

double mean(const std::vector<double>& x) {
  double t = 0;
  for (const double v : x) t += v;
  return t / double(x.size());
}

// One standard deviation of a jackknife error over N blocks (Gaussian block means).
double jackknife_uncertainty(double error, std::size_t blocks) {
  return blocks >= 2 ? error / std::sqrt(2.0 * double(blocks - 1)) : std::nan("");
}

// An angle in degrees into [0, 180).
double fold_degrees(double a) {
  if (a < 0) a += 180.0;
  return a >= 180.0 ? a - 180.0 : a;
}

// The director (degrees, [-90, 90)) of the averaged order tensor (<cos 2 theta>, <sin 2 theta>),
// by jackknife with its replicas unwrapped to within 90 deg of the full estimate: per-sample
// directors are angles mod 180 deg and are not averaged.
Estimate director_of(const std::vector<double>& c2, const std::vector<double>& s2, double spacing,
                     const SummaryOptions& o) {
  const auto angle = [](double c, double s) { return 0.5 * std::atan2(s, c) * 180.0 / kPi; };
  const double ref = angle(mean(c2), mean(s2));
  const std::vector<SeriesView> views{c2, s2};
  const BlockSizeChoice choice = choose_block_size(views);
  const std::size_t bs = std::max<std::size_t>(1, choice.block_size);
  const auto f = [&](const std::vector<double>& m) {
    return ref + std::remainder(angle(m[0], m[1]) - ref, 180.0);
  };
  const JackknifeResult jk = jackknife(views, BlockSize{bs}, f);
  Estimate e;
  e.value = jk.value >= 90.0 ? jk.value - 180.0 : (jk.value < -90.0 ? jk.value + 180.0 : jk.value);
  e.samples = (long long)c2.size();
  e.block_size = (long long)bs;
  const auto lin =
      linearised_series(views, [&](const std::vector<double>& m) { return std::vector{f(m)}; });
  apply_error_rule(e, jk.error, jackknife_uncertainty(jk.error, jk.num_blocks),
                   gamma_analysis(lin[0]), lin[0], spacing, o);
  return e;
}

}  // namespace

Summary summarize(const SampleSeries& s, double gdot, const SummaryOptions& o) {
  Summary out;
  double spacing = std::nan("");
  if (s.rows() >= 2) {
    const std::vector<double>& g = s.column("strain");
    spacing = (g.back() - g.front()) / double(g.size() - 1);
  }
  for (const auto& name : s.names())
    if (name != "strain" && name != "theta2")
      out["mean/" + name] = mean_of(s.column(name), spacing, o);
  if (s.rows() < 2) return out;
  out["theta2"] = director_of(s.column("cos2"), s.column("sin2"), spacing, o);

  const std::vector<double> pxx = combine(s.column("pxx_el"), s.column("pxx_dis"), 1, 1);
  const std::vector<double> pxy = combine(s.column("pxy_el"), s.column("pxy_dis"), 1, 1);
  const std::vector<double> pyx = combine(s.column("pyx_el"), s.column("pyx_dis"), 1, 1);
  const std::vector<double> pyy = combine(s.column("pyy_el"), s.column("pyy_dis"), 1, 1);
  out["p_el"] = mean_of(combine(s.column("pxx_el"), s.column("pyy_el"), 0.5, 0.5), spacing, o);
  out["p_dis"] = mean_of(combine(s.column("pxx_dis"), s.column("pyy_dis"), 0.5, 0.5), spacing, o);

  // Non-linear in the averaged tensor: jackknife over blocks longer than the longest correlation
  // of the four components.
  const std::vector<SeriesView> views{pxx, pxy, pyx, pyy};
  const BlockSizeChoice choice = choose_block_size(views);
  static const char* kNames[] = {"p",  "sigma_xy", "N1",    "sigma", "theta_minus",
                                 "mu", "eta",      "eta_p", "J"};
  // theta_minus is an angle modulo 180 deg: every estimate is unwrapped to within 90 deg of the
  // full one, so that replicas on both sides of the 0/180 fold are a small angle apart, not 180.
  const double ref = rheology({mean(pxx), mean(pxy), mean(pyx), mean(pyy)}, gdot).theta_minus_deg;
  const auto f = [gdot, ref](const std::vector<double>& m) {
    const Rheology h = rheology({m[0], m[1], m[2], m[3]}, gdot);
    const double theta = ref + std::remainder(h.theta_minus_deg - ref, 180.0);
    return std::vector<double>{h.p, h.sigma_xy, h.N1, h.sigma, theta, h.mu, h.eta, h.eta_p, h.J};
  };
  const std::size_t bs = std::max<std::size_t>(1, choice.block_size);
  const JackknifeMultiResult jk = jackknife_multi(views, BlockSize{bs}, f);
  const std::vector<std::vector<double>> lin = linearised_series(views, f);
  for (std::size_t k = 0; k < jk.value.size(); ++k) {
    Estimate e;
    e.value = jk.value[k];
    if (kNames[k] == std::string("theta_minus")) e.value = fold_degrees(e.value);
    e.samples = (long long)s.rows();
    e.block_size = (long long)bs;
    apply_error_rule(e, jk.error[k], jackknife_uncertainty(jk.error[k], jk.num_blocks),
                     gamma_analysis(lin[k]), lin[k], spacing, o);
    out[kNames[k]] = e;
  }
  return out;
}

}  // namespace sphero
