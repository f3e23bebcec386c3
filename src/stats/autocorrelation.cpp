#include "sphero/stats/autocorrelation.hpp"

#include <cmath>
#include <complex>
#include <limits>
#include <stdexcept>
#include <string>

namespace sphero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

// In-place iterative radix-2 FFT; a.size() a power of two. inverse: exp(+i...), unnormalised.
void fft(std::vector<std::complex<double>>& a, bool inverse) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  // Twiddles from the angle directly (a table for the full size), not by repeated
  // multiplication: no drift of the roots.
  std::vector<std::complex<double>> w(n / 2);
  for (std::size_t k = 0; k < n / 2; ++k) {
    const double ang = 2 * kPi * double(k) / double(n) * (inverse ? 1 : -1);
    w[k] = {std::cos(ang), std::sin(ang)};
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t half = len / 2, stride = n / len;
    for (std::size_t i = 0; i < n; i += len) {
      for (std::size_t k = 0; k < half; ++k) {
        const std::complex<double> u = a[i + k];
        // Written out: operator* checks for infinities (__muldc3) on every product.
        const std::complex<double> b = a[i + k + half], t = w[k * stride];
        const std::complex<double> v(b.real() * t.real() - b.imag() * t.imag(),
                                     b.real() * t.imag() + b.imag() * t.real());
        a[i + k] = u + v;
        a[i + k + half] = u - v;
      }
    }
  }
}

}  // namespace

std::vector<double> autocovariance(const double* x, std::size_t n, std::size_t max_lag) {
  if (x == nullptr && n > 0) throw std::invalid_argument("autocovariance: null data pointer");
  if (n == 0) return {};
  if (max_lag >= n)
    throw std::invalid_argument("autocovariance: max_lag " + std::to_string(max_lag) +
                                " >= n = " + std::to_string(n));
  double mean = 0;
  for (std::size_t i = 0; i < n; ++i) mean += x[i];
  mean /= double(n);
  std::size_t m = 1;
  while (m < 2 * n) m <<= 1;
  std::vector<std::complex<double>> a(m);
  for (std::size_t i = 0; i < n; ++i) a[i] = x[i] - mean;
  fft(a, false);
  for (auto& v : a) v = std::norm(v);
  fft(a, true);
  std::vector<double> g(max_lag + 1);
  for (std::size_t t = 0; t <= max_lag; ++t) g[t] = a[t].real() / double(m) / double(n - t);
  return g;
}

GammaResult gamma_analysis(const double* x, std::size_t n, const GammaOptions& options) {
  if (x == nullptr && n > 0) throw std::invalid_argument("gamma_analysis: null data pointer");
  if (!(options.S > 0) || !std::isfinite(options.S))
    throw std::invalid_argument("gamma_analysis: S must be finite and > 0");
  GammaResult r;
  r.num_samples = n;
  r.error = r.error_uncertainty = r.tau_int = r.tau_int_error = r.variance = kNaN;
  if (n == 0) {
    r.mean = kNaN;
    return r;
  }
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += x[i];
  r.mean = sum / double(n);
  if (!std::isfinite(r.mean)) {
    r.mean = kNaN;
    return r;
  }
  if (n < 2) return r;
  const std::size_t wmax =
      std::max<std::size_t>(1, std::min(options.max_window ? options.max_window : n / 2, n - 1));
  const std::vector<double> g = autocovariance(x, n, wmax);
  if (!(g[0] > 0)) {  // constant series
    r.variance = r.error = r.error_uncertainty = r.tau_int_error = 0;
    r.tau_int = 0.5;
    return r;
  }
  const double nd = double(n);
  std::size_t w = wmax;
  double c = g[0];
  for (std::size_t t = 1; t <= wmax; ++t) {
    c += 2 * g[t];
    const double tau = c / (2 * g[0]);
    const double tau_w =
        tau > 0.5 ? options.S / std::log((2 * tau + 1) / (2 * tau - 1)) : 1e-300;  // white
    const double gw = std::exp(-double(t) / tau_w) - tau_w / std::sqrt(double(t) * nd);
    if (gw < 0) {
      w = t;
      r.window_found = true;
      break;
    }
  }
  double cw = g[0];
  for (std::size_t t = 1; t <= w; ++t) cw += 2 * g[t];
  const double shift = cw / nd;  // bias of every Gamma(t) from the estimated mean
  const double g0 = g[0] + shift;
  cw = g0;
  for (std::size_t t = 1; t <= w; ++t) cw += 2 * (g[t] + shift);
  r.window = w;
  r.variance = g0;
  if (!(cw > 0)) {  // anticorrelated beyond the resolution: no positive variance of the mean
    r.error = 0;
    r.error_uncertainty = 0;
    r.tau_int = 0;
    r.tau_int_error = 0;
    return r;
  }
  r.error = std::sqrt(cw / nd);
  r.error_uncertainty = r.error * std::sqrt((double(w) + 0.5) / nd);
  r.tau_int = cw / (2 * g0);
  r.tau_int_error = 2 * r.tau_int * std::sqrt(std::max(0.0, double(w) + 0.5 - r.tau_int) / nd);
  return r;
}

GammaResult gamma_analysis(const std::vector<double>& x, const GammaOptions& options) {
  return gamma_analysis(x.data(), x.size(), options);
}

std::vector<std::vector<double>> linearised_series(const std::vector<SeriesView>& series,
                                                   const VectorFunction& f) {
  if (series.empty()) throw std::invalid_argument("linearised_series: no series");
  const std::size_t n = series[0].size;
  if (n == 0) throw std::invalid_argument("linearised_series: empty series");
  for (const SeriesView& s : series) {
    if (s.size != n) throw std::invalid_argument("linearised_series: lengths differ");
    if (s.data == nullptr) throw std::invalid_argument("linearised_series: null data pointer");
  }
  const std::size_t k = series.size();
  std::vector<double> mean(k, 0.0), step(k, 0.0);
  for (std::size_t a = 0; a < k; ++a) {
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) s += series[a].data[i];
    mean[a] = s / double(n);
    double v = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double d = series[a].data[i] - mean[a];
      v += d * d;
    }
    v /= double(n);
    step[a] = v > 0 ? 0.5 * std::sqrt(v / double(n)) : 1e-8 * std::max(std::fabs(mean[a]), 1.0);
  }
  const std::size_t outputs = f(mean).size();
  std::vector<std::vector<double>> grad(k);
  for (std::size_t a = 0; a < k; ++a) {
    std::vector<double> up = mean, down = mean;
    up[a] += step[a];
    down[a] -= step[a];
    const std::vector<double> fu = f(up), fd = f(down);
    if (fu.size() != outputs || fd.size() != outputs)
      throw std::invalid_argument("linearised_series: f returned another number of outputs");
    grad[a].resize(outputs);
    for (std::size_t j = 0; j < outputs; ++j) grad[a][j] = (fu[j] - fd[j]) / (2 * step[a]);
  }
  std::vector<std::vector<double>> out(outputs, std::vector<double>(n, 0.0));
  for (std::size_t a = 0; a < k; ++a) {
    const double* d = series[a].data;
    for (std::size_t j = 0; j < outputs; ++j) {
      const double df = grad[a][j];
      double* o = out[j].data();
      for (std::size_t i = 0; i < n; ++i) o[i] += df * (d[i] - mean[a]);
    }
  }
  return out;
}

}  // namespace sphero
