#pragma once
// Synthetic correlated series for the statistics tests.
#include <cmath>
#include <cstddef>
#include <vector>

#include "rng.hpp"

namespace sphero::test {

// Stationary unit-variance AR(1): x_0 ~ N(0,1), x_t = rho x_{t-1} + sqrt(1-rho^2) eps_t, from
// the portable normal deviates of Rng (the same series on every standard library).
inline std::vector<double> ar1(std::size_t n, double rho, Rng& rng) {
  const double c = std::sqrt(1.0 - rho * rho);
  std::vector<double> x(n);
  double v = rng.normal();
  for (std::size_t t = 0; t < n; ++t) {
    x[t] = v;
    v = rho * v + c * rng.normal();
  }
  return x;
}

// Two time scales: sqrt(1 - w) a_t + sqrt(w) b_t with a, b independent unit-variance AR(1) of
// coefficients rho_fast, rho_slow: unit variance, autocorrelation (1 - w) rho_fast^t + w
// rho_slow^t.
inline std::vector<double> two_scale(std::size_t n, double rho_fast, double rho_slow, double w,
                                     Rng& rng) {
  const std::vector<double> a = ar1(n, rho_fast, rng);
  const std::vector<double> b = ar1(n, rho_slow, rng);
  std::vector<double> x(n);
  for (std::size_t t = 0; t < n; ++t) x[t] = std::sqrt(1 - w) * a[t] + std::sqrt(w) * b[t];
  return x;
}

// Exact variance of the mean of n samples of a stationary unit-variance AR(1):
// (1/n^2) sum_{s,t} rho^|s-t| = (1/n^2) (n + 2 sum_{t=1}^{n-1} (n - t) rho^t).
inline double ar1_mean_variance(std::size_t n, double rho) {
  double s = double(n), p = 1;
  for (std::size_t t = 1; t < n; ++t) {
    p *= rho;
    s += 2.0 * double(n - t) * p;
  }
  return s / (double(n) * double(n));
}

// The same for two_scale: the variances of the two parts add.
inline double two_scale_mean_variance(std::size_t n, double rho_fast, double rho_slow, double w) {
  return (1 - w) * ar1_mean_variance(n, rho_fast) + w * ar1_mean_variance(n, rho_slow);
}

// tau_int = 1/2 + sum_{t >= 1} rho(t) of an AR(1): (1 + rho) / (2 (1 - rho)).
inline double ar1_tau_int(double rho) {
  return (1 + rho) / (2 * (1 - rho));
}

}  // namespace sphero::test
