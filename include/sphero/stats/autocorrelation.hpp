#pragma once
// Error of the mean of a correlated time series from its autocorrelation function: U. Wolff's
// Gamma method with automatic windowing (U. Wolff, Comput. Phys. Commun. 156, 143 (2004)). Unlike
// blocking it needs no plateau: the sum of the autocorrelation function is cut at a window W chosen
// from the data, which balances the bias of the cut against the noise of the tail.
//
// For a series x_1..x_n with mean xbar (Wolff's eqs. (31)-(35), (41), (42), (52)):
//   Gamma(t)  = (1/(n-t)) sum_{i=1}^{n-t} (x_i - xbar)(x_{i+t} - xbar)
//   C(W)      = Gamma(0) + 2 sum_{t=1}^{W} Gamma(t),      tau_int(W) = C(W) / (2 Gamma(0))
//   window    the first W >= 1 with g(W) = exp(-W/tau_W) - tau_W / sqrt(W n) < 0, where
//             tau_W = S / ln((2 tau_int(W) + 1) / (2 tau_int(W) - 1)) (a tiny tau_W once
//             tau_int(W) <= 1/2: white noise stops at W = 1); S = 1.5 by default.
//   bias      Gamma(t) += C(W)/n for all t (the mean was estimated), C(W) recomputed from these
//   error     sqrt(C(W) / n): one standard deviation of xbar
//   tau_int   C(W) / (2 Gamma(0)), 1/2 for white noise, so var(xbar) = 2 tau_int Gamma(0) / n
//   d tau_int 2 tau_int sqrt((W + 1/2 - tau_int) / n)                  (eq. (42))
//   d error   error sqrt((W + 1/2) / n)                                (the error of the error)
// Gamma(t) for all t comes from one FFT (radix-2, zero padded to >= 2n: no wrap-around), O(n log
// n).
//
// Derived quantities F = f(abar^1..abar^k): Wolff applies the method to the linearised series
//   x_i = sum_a (df/da_a)(abar) (a_i^a - abar^a),
// whose mean error is the error of F to leading order in 1/n (linearised_series).
//
// Limits: a mode slower than the window whose weight in Gamma(t) is below the noise of Gamma
// (about sqrt(2 tau / n)) is cut off, and the error and tau_int are then low without a sign of it;
// comparing with blocking (block_average.hpp) catches part of these.
#include <cstddef>
#include <vector>

#include "sphero/stats/jackknife.hpp"

namespace sphero {

struct GammaOptions {
  double S = 1.5;  // Wolff's S: tau_W = S tau_int for tau_int >> 1/2
  // Largest window; 0: n / 2. Where no W <= max_window passes, window_found is false.
  std::size_t max_window = 0;
};

struct GammaResult {
  std::size_t num_samples = 0;
  double mean = 0.0;
  double variance = 0.0;           // bias-corrected Gamma(0)
  double error = 0.0;              // one standard deviation of the mean
  double error_uncertainty = 0.0;  // error sqrt((W + 1/2) / n)
  double tau_int = 0.0;            // in samples; 1/2 for an uncorrelated series
  double tau_int_error = 0.0;      // eq. (42)
  std::size_t window = 0;          // W
  bool window_found = false;       // g(W) < 0 for some W <= max_window
};

// Gamma(t) for t = 0..max_lag (mean subtracted, normalised by n - t), by FFT. max_lag < n.
// Throws std::invalid_argument for x == nullptr with n > 0 or max_lag >= n (n > 0).
std::vector<double> autocovariance(const double* x, std::size_t n, std::size_t max_lag);

// The Gamma method on x[0..n). n < 2, or a constant series: mean (NaN for n = 0), error and
// tau_int NaN (a constant series: error 0, tau_int 1/2), window 0, window_found false. A
// non-finite sample gives NaN mean and error. Throws std::invalid_argument for x == nullptr with
// n > 0 or S <= 0.
GammaResult gamma_analysis(const double* x, std::size_t n, const GammaOptions& options = {});
GammaResult gamma_analysis(const std::vector<double>& x, const GammaOptions& options = {});

// The linearised series of each output of f at the means of the series: out[j][i] =
// sum_a (d f_j / d a_a) (a_i^a - abar^a), with the derivatives by central differences with step
// h_a = sqrt(var(a^a) / n) / 2 (the naive error of the mean: f is smooth on that scale), or
// 1e-8 max(|abar^a|, 1) for a constant series. f must be smooth near the means (unwrap angles).
// Throws std::invalid_argument for no series, lengths that differ, or an empty series.
std::vector<std::vector<double>> linearised_series(const std::vector<SeriesView>& series,
                                                   const VectorFunction& f);

}  // namespace sphero
