#pragma once
// A task's averages with one-standard-deviation errors, each from two estimators: block averaging
// (Flyvbjerg-Petersen; jackknife over the same blocks for quantities non-linear in the averages:
// sigma, theta_minus, mu, ...) and Wolff's Gamma method with automatic windowing (on the
// linearised series for the non-linear ones), see stats/block_average.hpp,
// stats/autocorrelation.hpp.
//
// The rule (apply_error_rule):
//   error     the larger of the blocking and Gamma-method errors (each can miss a slow mode the
//             other sees: blocking one its levels do not resolve, Gamma a tail beyond its window)
//   tau_int   integrated autocorrelation time in units of strain, the one that error implies:
//             error^2 = 2 tau_int var / (n spacing), var the bias-corrected variance of the samples
//   n_eff     effective number of independent samples, var / error^2 = n / (2 tau_int / spacing)
//   converged n_eff >= min_n_eff, the Gamma method found its window, the two errors agree within
//             agreement_sigmas combined uncertainties (blocking: error / sqrt(2 (N_b - 1)), Gamma:
//             error sqrt((W + 1/2) / n)), and the run's pieces agree with that error: the means of
//             its 4 and of its 16 equal pieces scatter as it says (drift_chi2 below chi^2_0.99
//             with 3 and 15 degrees of freedom: 11.34, 30.58). That last test sees a slow mode the
//             other two miss: one too small in Gamma(t) to stop the window (the slow part of a
//             mostly fast quantity), or a drift, shows up as pieces that differ by more than the
//             error allows. Meaning: the error is trusted to about 20% (spread over error between
//             0.8 and 1.25); min_n_eff is calibrated on real runs (README,
//             tests/validation/test_error_calibration.cpp).
//   strain_needed  the sampled strain (after the transient) at which n_eff reaches min_n_eff at the
//             present tau_int; where another condition fails, at least twice the present length
//             (the slow mode's time is not known yet).
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "sphero/measure/sampler.hpp"
#include "sphero/stats/autocorrelation.hpp"

namespace sphero {

struct Estimate {
  double value = 0;
  double error = 0;
  bool converged = false;  // see the rule above
  long long samples = 0;   // samples that entered (finite ones)
  long long block_size = 0;
  double tau_int = std::numeric_limits<double>::quiet_NaN();  // strain
  double tau_int_error = std::numeric_limits<double>::quiet_NaN();
  double n_eff = std::numeric_limits<double>::quiet_NaN();
  double strain_needed = std::numeric_limits<double>::quiet_NaN();  // sampled strain
  // The two estimates the error was chosen from (blocking or block jackknife; Gamma method), for
  // diagnostics: in memory only, not written to result files.
  double error_blocking = std::numeric_limits<double>::quiet_NaN();
  double error_gamma = std::numeric_limits<double>::quiet_NaN();
};

struct SummaryOptions {
  double min_n_eff = 100;  // calibrated: README "Errors and the converged flag"
  double agreement_sigmas = 2;
};

// Keys: "mean/<column>" for every series column but the per-sample director theta2, and the
// rheology: p, sigma_xy, sigma, theta_minus (degrees), N1, mu, eta, eta_p, J, plus p_el, p_dis
// (pressure parts), and theta2 (degrees, [-90, 90)): the director of the averaged order tensor
// (<cos 2 theta>, <sin 2 theta>). Angles (theta_minus, theta2) are unwrapped in the jackknife: an
// angle near its fold gets the error of its fluctuations. The sample spacing in strain is that of
// the series' strain column ((last - first) / (n - 1)); where that is not positive, tau_int and
// strain_needed are NaN (n_eff and the flag do not need it).
using Summary = std::map<std::string, Estimate>;

Summary summarize(const SampleSeries& s, double gdot, const SummaryOptions& options = {});

// The rule above: sets error, converged, tau_int, tau_int_error, n_eff and strain_needed of e
// from the blocking error (and its uncertainty) and the Gamma method's result on series (the
// samples, or the linearised series of a derived quantity), spacing the strain between samples.
void apply_error_rule(Estimate& e, double blocking_error, double blocking_uncertainty,
                      const GammaResult& gamma, const std::vector<double>& series, double spacing,
                      const SummaryOptions& options);

// The drift statistic: sum over P equal pieces q of (m_q - mbar)^2 / (P error^2), chi^2 with
// P - 1 degrees of freedom when the pieces are independent and error is the error of the whole
// run's mean (a piece's is sqrt(P) error). 0 for error 0 or fewer than P samples. Four pieces
// see a slow drift best, sixteen a slow part of a mostly fast quantity.
struct DriftTest {
  std::size_t pieces;
  double chi2;  // chi^2_0.99(pieces - 1)
};
constexpr DriftTest kDriftTests[] = {{4, 11.3449}, {16, 30.5779}};
double drift_chi2(const std::vector<double>& x, double error, std::size_t pieces);

}  // namespace sphero
