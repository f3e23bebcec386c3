#pragma once
// Error of the mean of a correlated time series by Flyvbjerg-Petersen blocking
// (H. Flyvbjerg, H. G. Petersen, J. Chem. Phys. 91, 461 (1989)), with the blocking level chosen
// automatically: the M test of M. Jonsson, Phys. Rev. E 98, 043304 (2018), plus two safeguards.
//
// Blocking: level l replaces the series by the means of consecutive blocks of 2^l samples,
// B_j = 2^-l sum_{t in block j} x_t, j = 0..N_l-1, N_l = floor(n / 2^l); the n - N_l 2^l samples
// at the end that do not fill a block are left out at that level (this is the usual "drop the odd
// sample" halving, applied level by level). Once blocks are longer than the correlation time the
// block means are independent and
//   error_l^2 = sum_j (B_j - Bbar)^2 / (N_l (N_l - 1))
// estimates var(xbar); below that, error_l is biased low. Levels run while N_l >= 2.
//
// Choosing the level (the plateau). With r_l the lag-1 autocorrelation of the block means at
// level l (r_l = c1/c0, c0 = sum_j (B_j - Bbar)^2, c1 = sum_j (B_j - Bbar)(B_{j+1} - Bbar)) and
//   M_l = sum_{k >= l} N_k r_k^2,
// which for independent block means at all levels k >= l is asymptotically chi^2 with L - l
// degrees of freedom (L = number of levels), the chosen level is the first l with
//   (a) M_l < chi^2_{0.99}(L - l)                 (Jonsson's M test: no level from l up shows
//                                                  correlation between neighbouring blocks),
//   (b) N_l r_l^2 < chi^2_{0.99}(1) = 6.63        (level l itself is not visibly correlated),
//   (c) 2^l >= block_to_tau * (tau_l - 1/2),  tau_l = (1/2)(error_l / error_0)^2  (default 16).
// Why these: (a) is a test with a known false-alarm rate that uses every level at once, where a
// pairwise plateau search compares against the top levels' huge error bars. On its own it is too
// lenient: it accepts once the residual correlation drops below its detection limit ~2.6/sqrt(N),
// which for AR(1) left the error ~5% low at n ~ 10^4 tau_int and ~20% low at n ~ 100 tau_int.
// (b) stops the sum in (a) from diluting one clearly correlated level among many nearly empty
// top levels. (c) bounds the bias directly: error_l^2 is low by about (tau_int - 1/2) / 2^l times
// a factor between 1 and 2 (for AR(1) 2/(1+rho), for large 2^l), so (c) keeps the error within
// 1/(2 block_to_tau) (strong correlation) to 1/block_to_tau (weak) of its plateau, 3-6% at the
// default; tau_l is measured self-consistently at the same level, like Sokal's automatic
// windowing, and tau_l - 1/2 = 0 lets white noise stop at level 0.
// Limit: a slow mode of small weight (tau_exp >> tau_int) can pass (c) early; (a) and (b) usually
// catch it through its correlation between blocks.
//
// Convergence rule: `converged` is true when some level passes (a)-(c) AND that level still has
// at least min_blocks blocks (default 32: the error is then good to 1/sqrt(2 (N - 1)) ~ 13%).
// Together with (c) this needs about n >= 512 tau_int samples; below that the tests have no
// power on a handful of blocks and `error` is either noisy (a level with few blocks passed) or
// biased low (none passed).
//
// Non-finite input: the caller decides what a NaN sample means. Here any non-finite sample (or a
// sum that overflows) gives mean = error = NaN, converged = false and no levels.
#include <cstddef>
#include <vector>

namespace sphero {

struct BlockingOptions {
  // Fewest blocks at the chosen level for the result to count as converged.
  std::size_t min_blocks = 32;
  // Rule (c): the chosen block must be at least this many times (tau_int - 1/2) long.
  double block_to_tau = 16.0;
};

// One blocking level: blocks of block_size = 2^level samples.
struct BlockingLevel {
  std::size_t level = 0;
  std::size_t block_size = 1;
  std::size_t num_blocks = 0;      // N_l = floor(n / 2^l)
  double error = 0.0;              // sqrt(c0 / (N_l (N_l - 1)))
  double error_uncertainty = 0.0;  // error / sqrt(2 (N_l - 1)), Gaussian block means
  double lag1_correlation = 0.0;   // r_l = c1 / c0 (0 when c0 = 0)
  double m_statistic = 0.0;        // M_l = sum_{k >= l} N_k r_k^2
  double m_threshold = 0.0;        // chi^2_{0.99}(L - l)
  double tau_int = 0.0;            // tau_l = (1/2)(error_l / error_0)^2 (0 when error_0 = 0)
};

struct BlockingResult {
  std::size_t num_samples = 0;
  double mean = 0.0;               // mean of all n samples
  double error = 0.0;              // error_l at the chosen level: one standard deviation of mean
  double error_uncertainty = 0.0;  // error_uncertainty at the chosen level
  std::size_t level = 0;           // chosen level
  std::size_t block_size = 1;      // 2^level
  std::size_t num_blocks = 0;      // blocks at the chosen level
  // Integrated autocorrelation time in samples, tau_int = (1/2) (error / error_0)^2, so that
  // var(mean) = 2 tau_int var(x) / n; 1/2 for an uncorrelated series, NaN when error_0 = 0.
  double tau_int = 0.0;
  bool converged = false;
  std::vector<BlockingLevel> levels;  // all levels with N_l >= 2, level 0 first
};

// Blocking analysis of x[0..n). If no level passes (a)-(c), the reported level is the highest
// one with at least min_blocks blocks (level 0 if none has), converged = false. n < 2: mean is x[0]
// (NaN for n = 0), error NaN, no levels, converged = false.
// Cost: O(n) time, one scratch buffer of n doubles. Throws std::invalid_argument for x == nullptr
// with n > 0, options.min_blocks < 2, or a negative or non-finite options.block_to_tau.
BlockingResult blocking_analysis(const double* x, std::size_t n,
                                 const BlockingOptions& options = {});
BlockingResult blocking_analysis(const std::vector<double>& x, const BlockingOptions& options = {});

}  // namespace sphero
