#pragma once
// Synthetic correlated series for the statistics tests.
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

namespace sphero::test {

// Stationary unit-variance AR(1): x_0 ~ N(0,1), x_t = rho x_{t-1} + sqrt(1-rho^2) eps_t.
inline std::vector<double> ar1(std::size_t n, double rho, std::mt19937_64& rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double c = std::sqrt(1.0 - rho * rho);
  std::vector<double> x(n);
  double v = gauss(rng);
  for (std::size_t t = 0; t < n; ++t) {
    x[t] = v;
    v = rho * v + c * gauss(rng);
  }
  return x;
}

}  // namespace sphero::test
