#include "sphero/stats/jackknife.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

namespace sphero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::size_t common_length(const std::vector<SeriesView>& series, const char* who) {
  if (series.empty()) throw std::invalid_argument(std::string(who) + ": no series given");
  const std::size_t n = series[0].size;
  for (std::size_t j = 0; j < series.size(); ++j) {
    if (series[j].data == nullptr && series[j].size > 0) {
      throw std::invalid_argument(std::string(who) + ": series " + std::to_string(j) +
                                  " has a null data pointer");
    }
    if (series[j].size != n) {
      throw std::invalid_argument(std::string(who) + ": series " + std::to_string(j) +
                                  " has length " + std::to_string(series[j].size) +
                                  " but series 0 has length " + std::to_string(n) +
                                  "; all series must be sampled at the same times");
    }
  }
  return n;
}

std::size_t block_count(BlockSize b, std::size_t n, const char* who) {
  if (b.size == 0) throw std::invalid_argument(std::string(who) + ": block size must be > 0");
  return n / b.size;
}

std::size_t block_count(NumBlocks b, std::size_t n, const char* who) {
  if (b.count == 0)
    throw std::invalid_argument(std::string(who) + ": number of blocks must be > 0");
  if (b.count > n) {
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(b.count) +
                                " blocks requested but the series have only " + std::to_string(n) +
                                " samples");
  }
  return b.count;
}

// Start of block i of nb over n samples, floor(i n / nb), without forming i n.
std::size_t block_start(std::size_t i, std::size_t n, std::size_t nb) {
  return i * (n / nb) + (i * (n % nb)) / nb;
}

// eval(means, out) writes f(means) into out (resizing it). The scalar and vector front ends share
// this, so the scalar path allocates nothing per call of f.
template <class Eval>
JackknifeMultiResult jackknife_core(const std::vector<SeriesView>& series, std::size_t n,
                                    std::size_t nb, const Eval& eval, const char* who) {
  JackknifeMultiResult result;
  result.num_blocks = nb;
  result.block_size = nb > 0 ? n / nb : 0;
  if (n == 0) return result;

  const std::size_t k = series.size();
  // Sums relative to the first sample of each series keep the leave-one-out differences
  // (total - block sum) free of cancellation against a large mean.
  std::vector<double> shift(k), total(k, 0.0);
  const bool blocked = nb >= 2;
  std::vector<double> sums(blocked ? k * nb : 0);
  for (std::size_t j = 0; j < k; ++j) {
    const double* x = series[j].data;
    shift[j] = x[0];
    if (blocked) {
      double* s = &sums[j * nb];
      for (std::size_t i = 0; i < nb; ++i) {
        const std::size_t end = block_start(i + 1, n, nb);
        double acc = 0.0;
        for (std::size_t t = block_start(i, n, nb); t < end; ++t) acc += x[t] - shift[j];
        s[i] = acc;
        total[j] += acc;
      }
    } else {
      for (std::size_t t = 0; t < n; ++t) total[j] += x[t] - shift[j];
    }
  }

  std::vector<double> means(k), out;
  const double dn = static_cast<double>(n);
  for (std::size_t j = 0; j < k; ++j) means[j] = shift[j] + total[j] / dn;
  eval(means, out);
  const std::size_t p = out.size();
  result.value = out;
  result.bias_corrected.assign(p, kNaN);
  result.error.assign(p, kNaN);
  if (!blocked) return result;

  std::vector<double> theta(nb * p);
  for (std::size_t i = 0; i < nb; ++i) {
    const double rest =
        static_cast<double>(n - (block_start(i + 1, n, nb) - block_start(i, n, nb)));
    for (std::size_t j = 0; j < k; ++j) means[j] = shift[j] + (total[j] - sums[j * nb + i]) / rest;
    eval(means, out);
    if (out.size() != p) {
      throw std::invalid_argument(std::string(who) + ": f returned " + std::to_string(out.size()) +
                                  " outputs for leave-out block " + std::to_string(i) + " but " +
                                  std::to_string(p) + " for the full means");
    }
    std::copy(out.begin(), out.end(), theta.begin() + static_cast<std::ptrdiff_t>(i * p));
  }

  const double dnb = static_cast<double>(nb);
  for (std::size_t q = 0; q < p; ++q) {
    double s = 0.0;
    for (std::size_t i = 0; i < nb; ++i) s += theta[i * p + q];
    const double bar = s / dnb;
    double ss = 0.0;
    for (std::size_t i = 0; i < nb; ++i) {
      const double d = theta[i * p + q] - bar;
      ss += d * d;
    }
    result.error[q] = std::sqrt((dnb - 1.0) / dnb * ss);
    result.bias_corrected[q] = dnb * result.value[q] - (dnb - 1.0) * bar;
  }
  return result;
}

JackknifeResult scalar(const std::vector<SeriesView>& series, std::size_t n, std::size_t nb,
                       const ScalarFunction& f) {
  const auto eval = [&f](const std::vector<double>& m, std::vector<double>& out) {
    out.assign(1, f(m));
  };
  const JackknifeMultiResult r = jackknife_core(series, n, nb, eval, "jackknife");
  JackknifeResult s;
  s.num_blocks = r.num_blocks;
  s.block_size = r.block_size;
  s.value = r.value.empty() ? kNaN : r.value[0];
  s.bias_corrected = r.bias_corrected.empty() ? kNaN : r.bias_corrected[0];
  s.error = r.error.empty() ? kNaN : r.error[0];
  return s;
}

JackknifeMultiResult multi(const std::vector<SeriesView>& series, std::size_t n, std::size_t nb,
                           const VectorFunction& f) {
  const auto eval = [&f](const std::vector<double>& m, std::vector<double>& out) { out = f(m); };
  return jackknife_core(series, n, nb, eval, "jackknife_multi");
}

}  // namespace

JackknifeResult jackknife(const std::vector<SeriesView>& series, BlockSize blocks,
                          const ScalarFunction& f) {
  const std::size_t n = common_length(series, "jackknife");
  return scalar(series, n, block_count(blocks, n, "jackknife"), f);
}

JackknifeResult jackknife(const std::vector<SeriesView>& series, NumBlocks blocks,
                          const ScalarFunction& f) {
  const std::size_t n = common_length(series, "jackknife");
  return scalar(series, n, block_count(blocks, n, "jackknife"), f);
}

JackknifeMultiResult jackknife_multi(const std::vector<SeriesView>& series, BlockSize blocks,
                                     const VectorFunction& f) {
  const std::size_t n = common_length(series, "jackknife_multi");
  return multi(series, n, block_count(blocks, n, "jackknife_multi"), f);
}

JackknifeMultiResult jackknife_multi(const std::vector<SeriesView>& series, NumBlocks blocks,
                                     const VectorFunction& f) {
  const std::size_t n = common_length(series, "jackknife_multi");
  return multi(series, n, block_count(blocks, n, "jackknife_multi"), f);
}

std::size_t plateau_block_size(const std::vector<BlockingResult>& results) {
  std::size_t size = 0;
  for (const BlockingResult& r : results) size = std::max(size, r.block_size);
  return size;
}

BlockSizeChoice choose_block_size(const std::vector<SeriesView>& series,
                                  const BlockingOptions& options) {
  const std::size_t n = common_length(series, "choose_block_size");
  BlockSizeChoice choice;
  choice.per_series.reserve(series.size());
  bool all = true;
  for (const SeriesView& s : series) {
    choice.per_series.push_back(blocking_analysis(s.data, s.size, options));
    all = all && choice.per_series.back().converged;
  }
  choice.block_size = plateau_block_size(choice.per_series);
  choice.converged = all && choice.block_size > 0 && n / choice.block_size >= options.min_blocks;
  return choice;
}

}  // namespace sphero
