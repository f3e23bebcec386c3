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

}  // namespace sphero::test
