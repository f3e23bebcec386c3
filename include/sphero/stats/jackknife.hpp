#pragma once
// Block jackknife for non-linear functions of several averaged time series, e.g. a ratio of two
// stresses, or (sigma, theta_minus, mu) computed from the same averaged observables.
//
// k series a^(1..k) of equal length n, sampled at the same times, are cut into N consecutive
// blocks that cover all n samples; block i holds samples [floor(i n / N), floor((i+1) n / N)), so
// block lengths differ by at most one. With abar the full means and abar_(i) the means with block i
// left out,
//   value          = f(abar)
//   theta_i        = f(abar_(i)),  theta_bar = (1/N) sum_i theta_i
//   error^2        = ((N - 1) / N) sum_i (theta_i - theta_bar)^2
//   bias_corrected = N value - (N - 1) theta_bar
// For a linear f and blocks of equal length this error equals the blocking error of the same
// linear combination at that block size (BlockingLevel::error). Blocks must be longer than the
// longest correlation time of any series: choose_block_size does that from blocking analyses.
//
// Non-finite samples, or f returning NaN, propagate to NaN results.
#include <cstddef>
#include <functional>
#include <vector>

#include "sphero/stats/block_average.hpp"

namespace sphero {

// A non-owning view of one series; converts implicitly from std::vector<double>, so a call can
// read jackknife({a, b}, BlockSize{64}, f). The data must outlive the view.
struct SeriesView {
  const double* data = nullptr;
  std::size_t size = 0;
  SeriesView() = default;
  SeriesView(const double* d, std::size_t n) : data(d), size(n) {}
  SeriesView(const std::vector<double>& v) : data(v.data()), size(v.size()) {}  // NOLINT
};

// How to cut the series: blocks of at least `size` samples (N = floor(n / size)), or N = `count`
// blocks.
struct BlockSize {
  std::size_t size;
};
struct NumBlocks {
  std::size_t count;
};

// f receives the k means, in the order of the series.
using ScalarFunction = std::function<double(const std::vector<double>& means)>;
using VectorFunction = std::function<std::vector<double>(const std::vector<double>& means)>;

struct JackknifeResult {
  double value = 0.0;           // f(full means)
  double bias_corrected = 0.0;  // N f(abar) - (N - 1) theta_bar
  double error = 0.0;           // jackknife standard error
  std::size_t num_blocks = 0;   // N
  std::size_t block_size = 0;   // floor(n / N): the shortest block
};

struct JackknifeMultiResult {
  std::vector<double> value;
  std::vector<double> bias_corrected;
  std::vector<double> error;
  std::size_t num_blocks = 0;
  std::size_t block_size = 0;
};

// Fewer than 2 blocks (block size > n / 2, or n < 2): error and bias_corrected are NaN, value is
// still f(abar) (when n = 0, f is not called: NaN, or empty vectors for jackknife_multi).
// Throws std::invalid_argument when there are no series, lengths differ, a series has a null
// pointer, the block size or count is 0, or the count exceeds n; jackknife_multi also when f does
// not return the same number of outputs on every call.
// Cost: O(k n) to form block sums, then N + 1 calls of f; scratch O(k N).
JackknifeResult jackknife(const std::vector<SeriesView>& series, BlockSize blocks,
                          const ScalarFunction& f);
JackknifeResult jackknife(const std::vector<SeriesView>& series, NumBlocks blocks,
                          const ScalarFunction& f);
JackknifeMultiResult jackknife_multi(const std::vector<SeriesView>& series, BlockSize blocks,
                                     const VectorFunction& f);
JackknifeMultiResult jackknife_multi(const std::vector<SeriesView>& series, NumBlocks blocks,
                                     const VectorFunction& f);

// The block size for jackknifing several series together: the largest chosen block_size among
// their blocking results, so the blocks outlast the longest correlation. 0 for no results.
std::size_t plateau_block_size(const std::vector<BlockingResult>& results);

struct BlockSizeChoice {
  std::size_t block_size = 0;  // plateau_block_size(per_series)
  // Every series' blocking converged, and each still has options.min_blocks blocks of block_size.
  bool converged = false;
  std::vector<BlockingResult> per_series;
};

// Runs blocking_analysis on every series and picks the block size as above. Throws
// std::invalid_argument like jackknife (no series, lengths differ).
BlockSizeChoice choose_block_size(const std::vector<SeriesView>& series,
                                  const BlockingOptions& options = {});

}  // namespace sphero
