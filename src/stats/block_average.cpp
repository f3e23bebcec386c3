#include "sphero/stats/block_average.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sphero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// chi^2 quantile at probability 0.99 for df degrees of freedom. Exact values (to 6 digits) up to
// df = 30, the Wilson-Hilferty approximation above (relative error < 1e-3 there); df is at most
// the number of levels, ~64.
double chi2_quantile_99(std::size_t df) {
  static constexpr double kTable[30] = {
      6.634897,  9.210340,  11.344867, 13.276704, 15.086272, 16.811894, 18.475307, 20.090235,
      21.665994, 23.209251, 24.724970, 26.216967, 27.688250, 29.141238, 30.577914, 31.999927,
      33.408664, 34.805306, 36.190869, 37.566235, 38.932173, 40.289360, 41.638398, 42.979820,
      44.314105, 45.641683, 46.962942, 48.278236, 49.587884, 50.892181};
  if (df >= 1 && df <= 30) return kTable[df - 1];
  const double k = static_cast<double>(df);
  const double z = 2.3263478740408408;  // standard normal quantile at 0.99
  const double a = 2.0 / (9.0 * k);
  const double c = 1.0 - a + z * std::sqrt(a);
  return k * c * c * c;
}

}  // namespace

BlockingResult blocking_analysis(const double* x, std::size_t n, const BlockingOptions& options) {
  if (x == nullptr && n > 0) {
    throw std::invalid_argument("blocking_analysis: null data pointer with n = " +
                                std::to_string(n));
  }
  if (options.min_blocks < 2) {
    throw std::invalid_argument("blocking_analysis: min_blocks must be >= 2, got " +
                                std::to_string(options.min_blocks));
  }
  if (!(options.block_to_tau >= 0.0) || !std::isfinite(options.block_to_tau)) {
    throw std::invalid_argument("blocking_analysis: block_to_tau must be finite and >= 0, got " +
                                std::to_string(options.block_to_tau));
  }
  BlockingResult result;
  result.num_samples = n;
  result.error = kNaN;
  result.error_uncertainty = kNaN;
  result.tau_int = kNaN;
  result.num_blocks = n;
  if (n == 0) {
    result.mean = kNaN;
    return result;
  }

  // Work relative to the first sample: a constant series then gives exact zeros, and a large
  // offset does not eat the digits of the fluctuations.
  const double shift = x[0];
  double sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum += x[i] - shift;
  if (!std::isfinite(sum)) {
    result.mean = kNaN;
    return result;
  }
  result.mean = shift + sum / static_cast<double>(n);
  if (n < 2) return result;

  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i) w[i] = x[i] - shift;

  std::size_t num_levels = 0;
  for (std::size_t m = n; m >= 2; m /= 2) ++num_levels;
  result.levels.resize(num_levels);

  std::size_t len = n;
  for (std::size_t l = 0; l < num_levels; ++l) {
    double s = 0.0;
    for (std::size_t i = 0; i < len; ++i) s += w[i];
    const double level_mean = s / static_cast<double>(len);
    double c0 = 0.0;
    double c1 = 0.0;
    double prev = w[0] - level_mean;
    c0 += prev * prev;
    for (std::size_t i = 1; i < len; ++i) {
      const double d = w[i] - level_mean;
      c0 += d * d;
      c1 += prev * d;
      prev = d;
    }
    const double nb = static_cast<double>(len);
    BlockingLevel& lv = result.levels[l];
    lv.level = l;
    lv.block_size = std::size_t{1} << l;
    lv.num_blocks = len;
    lv.error = std::sqrt(c0 / (nb * (nb - 1.0)));
    lv.error_uncertainty = lv.error / std::sqrt(2.0 * (nb - 1.0));
    lv.lag1_correlation = c0 > 0.0 ? c1 / c0 : 0.0;

    const std::size_t half = len / 2;
    for (std::size_t i = 0; i < half; ++i) w[i] = 0.5 * (w[2 * i] + w[2 * i + 1]);
    len = half;
  }

  // M_l accumulated from the top level down.
  double m_stat = 0.0;
  for (std::size_t l = num_levels; l-- > 0;) {
    BlockingLevel& lv = result.levels[l];
    const double r = lv.lag1_correlation;
    m_stat += static_cast<double>(lv.num_blocks) * r * r;
    lv.m_statistic = m_stat;
    lv.m_threshold = chi2_quantile_99(num_levels - l);
  }

  const double e0 = result.levels[0].error;
  for (BlockingLevel& lv : result.levels) {
    lv.tau_int = e0 > 0.0 ? 0.5 * (lv.error / e0) * (lv.error / e0) : 0.0;
  }

  // Rules (a)-(c) of the header.
  const double q1 = chi2_quantile_99(1);
  std::size_t chosen = num_levels;
  for (std::size_t l = 0; l < num_levels; ++l) {
    const BlockingLevel& lv = result.levels[l];
    const double r = lv.lag1_correlation;
    const bool m_test = lv.m_statistic < lv.m_threshold;
    const bool own_term = static_cast<double>(lv.num_blocks) * r * r < q1;
    const bool long_enough =
        static_cast<double>(lv.block_size) >= options.block_to_tau * (lv.tau_int - 0.5);
    if (m_test && own_term && long_enough) {
      chosen = l;
      break;
    }
  }
  const bool accepted = chosen < num_levels;
  if (!accepted) {
    chosen = 0;
    for (std::size_t l = 0; l < num_levels; ++l) {
      if (result.levels[l].num_blocks >= options.min_blocks) chosen = l;
    }
  }

  const BlockingLevel& best = result.levels[chosen];
  result.level = best.level;
  result.block_size = best.block_size;
  result.num_blocks = best.num_blocks;
  result.error = best.error;
  result.error_uncertainty = best.error_uncertainty;
  result.tau_int = e0 > 0.0 ? best.tau_int : kNaN;
  result.converged = accepted && best.num_blocks >= options.min_blocks;
  return result;
}

BlockingResult blocking_analysis(const std::vector<double>& x, const BlockingOptions& options) {
  return blocking_analysis(x.data(), x.size(), options);
}

}  // namespace sphero
