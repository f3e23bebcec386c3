#include "sphero/measure/contact_location.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphero/core/error.hpp"
#include "sphero/geometry/shape.hpp"
#include "sphero/stats/jackknife.hpp"

namespace sphero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kHalfPi = 0.5 * kPi;

std::complex<double> ipow(std::complex<double> z, int n) {
  std::complex<double> r(1.0, 0.0);
  for (int q = 0; q < n; ++q) r *= z;
  return r;
}

// Antiderivative of ((u + i)/(u - i))^k in u: with (u + i)/(u - i) = 1 + 2i/(u - i),
// sum_j C(k, j) (2i)^j I_j(u), I_0 = u, I_1 = log(u - i), I_j = (u - i)^(1-j) / (1 - j).
// log(u - i) is continuous for real u (u - i never meets the branch cut).
std::complex<double> flat_antiderivative(int k, double u) {
  const std::complex<double> two_i(0.0, 2.0), w(u, -1.0);
  std::complex<double> sum(u, 0.0), pow2i(1.0, 0.0);
  double binom = 1.0;
  for (int j = 1; j <= k; ++j) {
    binom = binom * double(k - j + 1) / double(j);
    pow2i *= two_i;
    const std::complex<double> I = j == 1 ? std::log(w) : 1.0 / (double(1 - j) * ipow(w, j - 1));
    sum += binom * pow2i * I;
  }
  return sum;
}

std::complex<double> flat_exp(int k, double u) {
  return ipow(std::complex<double>(u, 1.0) / std::complex<double>(u, -1.0), k);
}

}  // namespace

double arc_from_angle(double vartheta, double alpha) {
  const double vf = std::atan2(1.0, alpha);  // the flat side begins at vartheta = atan(1/alpha)
  const double H = kPi + 2 * alpha;
  if (vartheta <= vf) return vartheta + std::asin(alpha * std::sin(vartheta));
  if (vartheta >= kPi - vf) {
    const double v = kPi - vartheta;
    return H - (v + std::asin(alpha * std::sin(v)));
  }
  return kHalfPi + alpha - std::cos(vartheta) / std::sin(vartheta);
}

double angle_from_arc(double lambda, double alpha) {
  const double H = kPi + 2 * alpha;
  double l = lambda - H * std::floor(lambda / H);
  if (l >= H) l -= H;
  double v;
  if (l < kHalfPi) {
    v = std::atan2(std::sin(l), alpha + std::cos(l));
  } else if (l <= kHalfPi + 2 * alpha) {
    v = std::atan2(1.0, alpha - (l - kHalfPi));
  } else {
    const double phi = l - 2 * alpha;
    v = std::atan2(std::sin(phi), std::cos(phi) - alpha);
  }
  return v >= kPi ? v - kPi : v;
}

std::complex<double> flat_mean_exp(int m, double lambda_lo, double lambda_hi, double alpha) {
  if (m <= 0 || m % 2 != 0) throw Error("contact location: C_m needs an even m > 0");
  const int k = m / 2;
  // u = x/R on the (folded, upper) flat side.
  double a = alpha - (lambda_hi - kHalfPi), b = alpha - (lambda_lo - kHalfPi);
  if (a > b) std::swap(a, b);
  const double len = b - a;
  if (!(len > 0)) return flat_exp(k, a);
  if (len < 0.05) {
    // The integrand's poles sit at u = +-i, at least 1 away: 5-point Gauss-Legendre on a stretch
    // this short is exact to rounding.
    static const double x[5] = {0.0, 0.5384693101056831, -0.5384693101056831, 0.9061798459386640,
                                -0.9061798459386640};
    static const double wt[5] = {0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                 0.2369268850561891, 0.2369268850561891};
    const double mid = 0.5 * (a + b), half = 0.5 * len;
    std::complex<double> s(0.0, 0.0);
    for (int q = 0; q < 5; ++q) s += wt[q] * flat_exp(k, mid + half * x[q]);
    return 0.5 * s;
  }
  return (flat_antiderivative(k, b) - flat_antiderivative(k, a)) / len;
}

LocationBins::LocationBins(double alpha, int cap_bins, int flat_bins)
    : alpha_(alpha), cap_bins_(cap_bins), flat_bins_(flat_bins), pi_half_(kHalfPi) {
  if (!(alpha >= 0) || !std::isfinite(alpha))
    throw Error("contact location: alpha must be finite and >= 0, got " + std::to_string(alpha));
  if (cap_bins < 1 || flat_bins < 1)
    throw Error("contact location: need at least one bin per cap and on the flat side, got " +
                std::to_string(cap_bins) + " and " + std::to_string(flat_bins));
  const std::size_t n = size();
  arc_edges_.resize(n + 1);
  angle_edges_.resize(n + 1);
  const double fb = flat_begin(), fe = flat_end(), H = half_perimeter();
  const double vf = std::atan2(1.0, alpha);
  for (int k = 0; k < cap_bins; ++k) {
    const double phi = kHalfPi * k / cap_bins;
    arc_edges_[k] = phi;
    angle_edges_[k] = std::atan2(std::sin(phi), alpha + std::cos(phi));
  }
  for (int k = 0; k < flat_bins; ++k) {
    const double x = 2 * alpha * k / flat_bins;
    arc_edges_[cap_bins + k] = fb + x;
    angle_edges_[cap_bins + k] = k == 0 ? vf : std::atan2(1.0, alpha - x);
  }
  for (int k = 0; k < cap_bins; ++k) {
    // Mirror image of the right cap: vartheta -> pi - vartheta.
    arc_edges_[cap_bins + flat_bins + k] = fe + kHalfPi * k / cap_bins;
    angle_edges_[cap_bins + flat_bins + k] = kPi - angle_edges_[cap_bins - k];
  }
  angle_edges_[cap_bins] = vf;
  angle_edges_[cap_bins + flat_bins] = kPi - vf;
  arc_edges_[n] = H;
  angle_edges_[n] = kPi;
}

double LocationBins::fold(double lambda) const {
  const double H = half_perimeter();
  double l = lambda - H * std::floor(lambda / H);
  if (l >= H) l -= H;
  return l > 0 ? l : 0.0;
}

std::size_t LocationBins::bin_of_arc(double lambda) const {
  const double l = fold(lambda);
  const auto index = [](double frac, int n) {
    return std::size_t(std::clamp(int(std::floor(frac * n)), 0, n - 1));
  };
  if (l < flat_begin()) return index(l / kHalfPi, cap_bins_);
  if (l < flat_end())
    return std::size_t(cap_bins_) + index((l - flat_begin()) / (2 * alpha_), flat_bins_);
  return std::size_t(cap_bins_ + flat_bins_) + index((l - flat_end()) / kHalfPi, cap_bins_);
}

ContactLocationHistogram::ContactLocationHistogram(const LocationBins& bins,
                                                   std::size_t block_samples)
    : bins_(bins), nb_(bins.size()), block_samples_(block_samples) {
  if (block_samples == 0) throw Error("contact location: block_samples must be >= 1");
  current_.assign(width(), 0.0);
}

void ContactLocationHistogram::begin_sample(long long sample) {
  if (sample <= last_sample_)
    throw Error("contact location: sample numbers must increase, got " + std::to_string(sample) +
                " after " + std::to_string(last_sample_));
  const long long block = sample / (long long)block_samples_;
  if (current_block_ >= 0 && block != current_block_) {
    rows_.insert(rows_.end(), current_.begin(), current_.end());
    row_blocks_.push_back(double(current_block_));
    std::fill(current_.begin(), current_.end(), 0.0);
  }
  current_block_ = block;
  last_sample_ = sample;
  current_[2 * nb_ + 9] += 1;
  sample_ = SampleSums{};
}

void ContactLocationHistogram::check_open() const {
  if (current_block_ < 0) throw Error("contact location: a contact added before begin_sample");
}

void ContactLocationHistogram::add_point(double lambda, double w, double f) {
  check_open();
  const std::size_t k = bins_.bin_of_arc(lambda);
  const double v = angle_from_arc(bins_.fold(lambda), bins_.alpha());
  double* r = row();
  r[k] += w;
  r[nb_ + k] += w * f;
  r[2 * nb_] += w;
  r[2 * nb_ + 1] += w * f;
  sample_.weight += w;
  if (bins_.is_flat(k)) sample_.flat_weight += w;
  for (std::size_t q = 0; q < kContactOrders.size(); ++q) {
    const double m = kContactOrders[q];
    const std::complex<double> z = w * std::polar(1.0, m * v);
    r[2 * nb_ + 2 + 2 * q] += z.real();
    r[2 * nb_ + 3 + 2 * q] += z.imag();
    sample_.z[q] += z;
  }
  r[2 * nb_ + 8] += 1;
}

void ContactLocationHistogram::add_angle(double vartheta, double w, double f) {
  double v = std::fmod(vartheta, kPi);
  if (v < 0) v += kPi;
  add_point(arc_from_angle(v, bins_.alpha()), w, f);
}

void ContactLocationHistogram::add_stretch(double lambda_lo, double lambda_hi, double w, double f) {
  check_open();
  const double fb = bins_.flat_begin(), fe = bins_.flat_end();
  double a = std::clamp(std::min(lambda_lo, lambda_hi), fb, fe);
  double b = std::clamp(std::max(lambda_lo, lambda_hi), fb, fe);
  if (!(b > a)) {
    add_point(std::min(a, std::nextafter(fe, fb)), w, f);
    return;
  }
  const std::vector<double>& e = bins_.arc_edges();
  const std::size_t first = bins_.bin_of_arc(a);
  const std::size_t last = std::max(first, bins_.bin_of_arc(std::nextafter(b, a)));
  // Share w by the overlap of the stretch with each flat bin, normalised by the sum of the
  // overlaps so that the weight is conserved to rounding.
  double total = 0;
  for (std::size_t k = first; k <= last; ++k)
    total += std::max(0.0, std::min(b, e[k + 1]) - std::max(a, e[k]));
  double* r = row();
  for (std::size_t k = first; k <= last; ++k) {
    const double share = w * std::max(0.0, std::min(b, e[k + 1]) - std::max(a, e[k])) / total;
    r[k] += share;
    r[nb_ + k] += share * f;
  }
  r[2 * nb_] += w;
  r[2 * nb_ + 1] += w * f;
  sample_.weight += w;
  sample_.flat_weight += w;
  for (std::size_t q = 0; q < kContactOrders.size(); ++q) {
    const std::complex<double> z = w * flat_mean_exp(kContactOrders[q], a, b, bins_.alpha());
    r[2 * nb_ + 2 + 2 * q] += z.real();
    r[2 * nb_ + 3 + 2 * q] += z.imag();
    sample_.z[q] += z;
  }
  r[2 * nb_ + 8] += 1;
}

// All results from summed (or averaged: only ratios enter) row entries. With ref (the full
// estimate, for the jackknife) the angles are unwrapped to within pi/m of it.
std::vector<double> ContactLocationHistogram::evaluate(const std::vector<double>& s,
                                                       const std::vector<double>& ref) const {
  const std::size_t nq = kContactOrders.size();
  std::vector<double> out(2 * nb_ + 1 + 2 * nq, kNaN);
  const double W = s[2 * nb_], F = s[2 * nb_ + 1];
  if (!(bins_.alpha() > 0) || !(W > 0)) return out;
  const double H = bins_.half_perimeter(), mean_f = F / W;
  double side = 0;
  for (std::size_t k = 0; k < nb_; ++k) {
    out[k] = s[k] / W * H / bins_.arc_width(k);
    out[nb_ + k] = s[k] > 0 && mean_f > 0 ? (s[nb_ + k] / s[k]) / mean_f : kNaN;
    if (bins_.is_flat(k)) side += s[k];
  }
  out[2 * nb_] = side / W;
  for (std::size_t q = 0; q < nq; ++q) {
    const double m = kContactOrders[q], period = 2 * kPi / m;
    const std::complex<double> z(s[2 * nb_ + 2 + 2 * q], s[2 * nb_ + 3 + 2 * q]);
    out[2 * nb_ + 1 + q] = std::abs(z) / W;
    if (z == 0.0) continue;  // no direction
    double a = std::arg(z) / m;
    if (!ref.empty()) {
      const double r = ref[2 * nb_ + 1 + nq + q];
      a = r + std::remainder(a - r, period);
    } else if (a <= 0) {
      a += period;  // (0, 2 pi / m]
    }
    out[2 * nb_ + 1 + nq + q] = a;
  }
  return out;
}

LocationResult ContactLocationHistogram::result() const {
  const std::size_t w = width(), nrows = row_blocks_.size();
  std::vector<double> sums(current_);
  for (std::size_t r = 0; r < nrows; ++r)
    for (std::size_t c = 0; c < w; ++c) sums[c] += rows_[r * w + c];
  const std::vector<double> value = evaluate(sums, {});

  // Complete rows only for the errors.
  std::vector<const double*> complete;
  for (std::size_t r = 0; r < nrows; ++r)
    if (rows_[r * w + w - 1] == double(block_samples_)) complete.push_back(&rows_[r * w]);
  if (current_[w - 1] == double(block_samples_)) complete.push_back(current_.data());
  std::vector<double> error(value.size(), kNaN);
  if (complete.size() >= 2) {
    std::vector<std::vector<double>> cols(w, std::vector<double>(complete.size()));
    for (std::size_t r = 0; r < complete.size(); ++r)
      for (std::size_t c = 0; c < w; ++c) cols[c][r] = complete[r][c];
    const std::vector<SeriesView> series(cols.begin(), cols.end());
    const JackknifeMultiResult jk =
        jackknife_multi(series, NumBlocks{complete.size()},
                        [&](const std::vector<double>& means) { return evaluate(means, value); });
    error = jk.error;
  }

  LocationResult res;
  const std::size_t nq = kContactOrders.size();
  res.P.assign(value.begin(), value.begin() + nb_);
  res.P_error.assign(error.begin(), error.begin() + nb_);
  res.R.assign(value.begin() + nb_, value.begin() + 2 * nb_);
  res.R_error.assign(error.begin() + nb_, error.begin() + 2 * nb_);
  res.P_side = value[2 * nb_];
  res.P_side_error = error[2 * nb_];
  for (std::size_t q = 0; q < nq; ++q) {
    res.C[q] = value[2 * nb_ + 1 + q];
    res.C_error[q] = error[2 * nb_ + 1 + q];
    res.vartheta_m[q] = value[2 * nb_ + 1 + nq + q];
    res.vartheta_m_error[q] = error[2 * nb_ + 1 + nq + q];
  }
  res.weight = sums[2 * nb_];
  res.points = sums[2 * nb_ + 8];
  res.blocks = complete.size();
  return res;
}

void ContactLocationHistogram::save(ArrayMap& out, const std::string& prefix) const {
  out[prefix + "config"] = {bins_.alpha(), double(bins_.cap_bins()), double(bins_.flat_bins()),
                            double(block_samples_)};
  out[prefix + "arc_edges"] = bins_.arc_edges();
  out[prefix + "angle_edges"] = bins_.angle_edges();
  out[prefix + "state"] = {double(last_sample_), double(current_block_)};
  out[prefix + "current"] = current_;
  out[prefix + "rows"] = rows_;
  out[prefix + "row_blocks"] = row_blocks_;
}

void ContactLocationHistogram::load(const ArrayMap& in, const std::string& prefix) {
  const auto get = [&](const std::string& name) -> const std::vector<double>& {
    const auto it = in.find(prefix + name);
    if (it == in.end()) throw Error("contact location: saved state lacks '" + prefix + name + "'");
    return it->second;
  };
  const std::vector<double> config = {bins_.alpha(), double(bins_.cap_bins()),
                                      double(bins_.flat_bins()), double(block_samples_)};
  if (get("config") != config)
    throw Error("contact location: saved state '" + prefix +
                "' has another binning (alpha, cap_bins, flat_bins, block_samples) than this run");
  const std::vector<double>& state = get("state");
  const std::vector<double>& current = get("current");
  const std::vector<double>& rows = get("rows");
  const std::vector<double>& blocks = get("row_blocks");
  if (state.size() != 2 || current.size() != width() || rows.size() != blocks.size() * width())
    throw Error("contact location: saved state '" + prefix + "' has inconsistent sizes");
  last_sample_ = (long long)state[0];
  current_block_ = (long long)state[1];
  current_ = current;
  rows_ = rows;
  row_blocks_ = blocks;
  sample_ = SampleSums{};
}

}  // namespace sphero
