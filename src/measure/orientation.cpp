#include "sphero/measure/orientation.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "sphero/core/atan2.hpp"
#include "sphero/core/error.hpp"
#include "sphero/geometry/shape.hpp"
#include "sphero/stats/jackknife.hpp"

namespace sphero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// theta mod pi into [-pi/2, pi/2).
double fold_half(double t) {
  if (std::abs(t) <= kPi) {
    // The same as the remainder below for |t| <= pi (ties at +-pi/2 stay), cheaper; exact.
    if (t >= 0.5 * kPi) return t - kPi;
    return t < -0.5 * kPi ? t + kPi : t;
  }
  t = std::remainder(t, kPi);  // [-pi/2, pi/2]
  return t >= 0.5 * kPi ? t - kPi : t;
}

// arg / 2 mapped into [-pi/2, pi/2); NaN when z = 0.
double director(std::complex<double> z) {
  if (z == 0.0) return kNaN;
  return fold_half(0.5 * std::arg(z));
}

// The bin of theta folded into [-pi/2, pi/2) (NaN: bin 0).
inline double bin_of_folded(double t, int bins) {
  const double f = std::floor((t + 0.5 * kPi) / kPi * bins), top = bins - 1;
  return f > 0 ? (f < top ? f : top) : 0.0;
}

// For n directions: cos 2theta, sin 2theta and the bin of theta, with theta from atan2_poly,
// which lies in [-pi, pi] (or is NaN): there fold_half is two selects, which vectorise. add_angle
// folds with fold_half itself; a test compares the two.
void unit_parts(const double* __restrict ux, const double* __restrict uy, std::size_t n, int bins,
                double* __restrict c2, double* __restrict s2, double* __restrict bin) {
  const double h = 0.5 * kPi;
  for (std::size_t k = 0; k < n; ++k) {
    const double x = ux[k], y = uy[k], q = x * x + y * y;
    c2[k] = (x * x - y * y) / q;
    s2[k] = 2 * x * y / q;
    const double th = atan2_poly(y, x);
    bin[k] = bin_of_folded(th >= h ? th - kPi : (th < -h ? th + kPi : th), bins);
  }
}

int checked_bins(int bins) {
  if (bins < 1) throw Error("orientation: need at least one bin, got " + std::to_string(bins));
  return bins;
}

}  // namespace

namespace {

// The order of n directions from the sums of cos 2theta and sin 2theta.
NematicOrder order_of_sums(double sc, double ss, std::size_t n) {
  if (n == 0) return {kNaN, kNaN};
  const std::complex<double> z(sc / double(n), ss / double(n));
  return {std::abs(z), director(z)};
}

}  // namespace

NematicOrder nematic_order(const Configuration& c) {
  const std::size_t n = c.size();
  double sc = 0, ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double ux = c.ux[i], uy = c.uy[i], q = ux * ux + uy * uy;
    sc += (ux * ux - uy * uy) / q;
    ss += 2 * ux * uy / q;
  }
  return order_of_sums(sc, ss, n);
}

OrientationHistogram::OrientationHistogram(int bins, std::size_t block_samples)
    : nb_(checked_bins(bins)), blocks_(std::size_t(nb_) + 4, block_samples, "orientation") {}

std::vector<double> OrientationHistogram::edges() const {
  std::vector<double> e(std::size_t(nb_) + 1);
  for (int k = 0; k <= nb_; ++k) e[std::size_t(k)] = -0.5 * kPi + kPi * k / nb_;
  return e;
}

void OrientationHistogram::begin_sample(long long sample) {
  blocks_.begin_sample(sample);
}

void OrientationHistogram::add_parts(double c2, double s2, double bin) {
  double* r = blocks_.open_row("an angle");
  r[std::size_t(bin)] += 1;
  r[std::size_t(nb_)] += c2;
  r[std::size_t(nb_) + 1] += s2;
  r[std::size_t(nb_) + 2] += 1;
}

void OrientationHistogram::add(double ux, double uy) {
  double c2, s2, bin;  // what add_sample computes, for one direction
  unit_parts(&ux, &uy, 1, nb_, &c2, &s2, &bin);
  add_parts(c2, s2, bin);
}

void OrientationHistogram::add_angle(double theta) {
  add_parts(std::cos(2 * theta), std::sin(2 * theta), bin_of_folded(fold_half(theta), nb_));
}

NematicOrder OrientationHistogram::add_sample(long long sample, const Configuration& c) {
  begin_sample(sample);
  double* r = blocks_.open_row("an angle");
  // What add does for each particle, with the angles, cos 2theta, sin 2theta and bins of a
  // chunk in a loop that vectorises, and the sums in registers, in the same order (the same
  // bits; the counts are small integers, exact in any order). The sample's own sums, from zero,
  // give its nematic order: nematic_order's bits without its pass.
  constexpr std::size_t kChunk = 64;
  double c2[kChunk], s2[kChunk], bin[kChunk];
  const std::size_t n = c.size(), nb = std::size_t(nb_);
  double sum_c2 = r[nb], sum_s2 = r[nb + 1], sc = 0, ss = 0;
  for (std::size_t b = 0; b < n; b += kChunk) {
    const std::size_t m = std::min(kChunk, n - b);
    unit_parts(c.ux.data() + b, c.uy.data() + b, m, nb_, c2, s2, bin);
    for (std::size_t k = 0; k < m; ++k) {
      r[std::size_t(bin[k])] += 1;
      sum_c2 += c2[k];
      sum_s2 += s2[k];
      sc += c2[k];
      ss += s2[k];
    }
  }
  r[nb] = sum_c2;
  r[nb + 1] = sum_s2;
  r[nb + 2] += double(n);
  return order_of_sums(sc, ss, n);
}

// [P_0 .. P_{nb-1}, S2, theta2] from summed (or averaged) row entries; theta2 unwrapped to within
// pi/2 of ref when given.
std::vector<double> OrientationHistogram::evaluate(const std::vector<double>& s,
                                                   const std::vector<double>& ref) const {
  const std::size_t nb = std::size_t(nb_);
  std::vector<double> out(nb + 2, kNaN);
  const double n = s[nb + 2];
  if (!(n > 0)) return out;
  const double dtheta = kPi / nb_;
  for (std::size_t k = 0; k < nb; ++k) out[k] = s[k] / (n * dtheta);
  const std::complex<double> z(s[nb] / n, s[nb + 1] / n);
  out[nb] = std::abs(z);
  out[nb + 1] = director(z);
  if (!ref.empty()) out[nb + 1] = ref[nb + 1] + std::remainder(out[nb + 1] - ref[nb + 1], kPi);
  return out;
}

OrientationResult OrientationHistogram::result() const {
  const std::size_t nb = std::size_t(nb_);
  const BlockRows::Estimate est =
      blocks_.estimate([this](const std::vector<double>& s, const std::vector<double>& ref) {
        return evaluate(s, ref);
      });
  const std::vector<double>&sums = est.sums, &value = est.value, &error = est.error;
  const std::size_t complete = est.complete;
  OrientationResult res;
  res.P.assign(value.begin(), value.begin() + long(nb));
  res.P_error.assign(error.begin(), error.begin() + long(nb));
  res.S2 = value[nb];
  res.S2_error = error[nb];
  res.theta2 = value[nb + 1];
  res.theta2_error = error[nb + 1];
  res.count = sums[nb + 2];
  res.blocks = complete;
  return res;
}

void OrientationHistogram::save(ArrayMap& out, const std::string& prefix) const {
  blocks_.save(out, prefix, {double(nb_), double(blocks_.block_samples)});
  out[prefix + "edges"] = edges();
}

void OrientationHistogram::load(const ArrayMap& in, const std::string& prefix) {
  blocks_.load(in, prefix, {double(nb_), double(blocks_.block_samples)}, "bins, block_samples");
}

}  // namespace sphero
