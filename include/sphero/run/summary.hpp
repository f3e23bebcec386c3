#pragma once
// A task's averages with one-standard-deviation errors: block averaging (Flyvbjerg-Petersen) for
// means of the per-sample series, jackknife over the same blocks for quantities non-linear in the
// averages (sigma, theta_minus, mu, ...).
#include <map>
#include <string>

#include "sphero/measure/sampler.hpp"

namespace sphero {

struct Estimate {
  double value = 0;
  double error = 0;
  bool converged = false;  // false: too few blocks for the error to have converged
  long long samples = 0;   // samples that entered (finite ones)
  long long block_size = 0;
};

// Keys: "mean/<column>" for every series column, and the rheology: p, sigma_xy, sigma,
// theta_minus (degrees), N1, mu, eta, eta_p, J, plus p_el, p_dis (pressure parts).
using Summary = std::map<std::string, Estimate>;

Summary summarize(const SampleSeries& s, double gdot);

}  // namespace sphero
