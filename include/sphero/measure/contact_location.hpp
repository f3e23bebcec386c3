#pragma once
// Where on its surface a particle is touched (SPEC section 2): the distribution P(vartheta) per
// unit surface length, the force ratio R(vartheta), P_side and the contact order C_m, vartheta_m.
//
// Surface coordinate. Everything is in units of the cap radius R, so small and big particles of a
// bidisperse system (same alpha = A/R) share one geometry and one histogram; P is a ratio of
// lengths (Lp / arc of a bin), the same in any unit. A surface point is labelled by its arc
// coordinate lambda along the folded half perimeter, counter-clockwise from the tip at
// vartheta = 0 (units of R, total H = pi + 2 alpha):
//   right cap  lambda in [0, pi/2):               vartheta = atan2(sin lambda, alpha + cos lambda)
//   flat side  lambda in [pi/2, pi/2 + 2 alpha]:  x/R = alpha - (lambda - pi/2),
//                                                 vartheta = atan2(1, x/R)
//   left cap   lambda in (pi/2 + 2 alpha, H):     phi = lambda - 2 alpha,
//                                                 vartheta = atan2(sin phi, cos phi - alpha)
// Folding vartheta -> vartheta mod pi is the point reflection through the centre, i.e.
// lambda -> lambda mod H on the full perimeter; vartheta -> pi - vartheta is never applied.
// The flat side spans vartheta in [atan(1/alpha), pi - atan(1/alpha)] = pi/2 -+ atan(alpha).
//
// Bins: uniform in arc length separately on each cap (cap_bins on [0, pi/2), cap_bins on the left
// cap) and on the flat side (flat_bins), so bin edges fall exactly on the ends of the flat side at
// any alpha. With arc widths dlambda_k (units of R, one half of the surface; the folded bin
// collects both halves) and weights w_k,
//   P_k      = (w_k / W) * H / dlambda_k               (= (w_k/W) Lp / (arc of both halves))
//   R_k      = (F_k / w_k) / (F / W)                   (F_k: force-weighted w_k; NaN if w_k = 0)
//   P_side   = sum_{flat k} w_k / W
//   C_m      = |Z_m| / W,  vartheta_m = arg(Z_m) / m in (0, 2 pi / m],
//              Z_m = sum w exp(i m vartheta)
// so sum_k P_k dlambda_k / H = 1. An empty bin has P_k = 0 (a valid estimate); everything is NaN
// when W = 0 or alpha = 0 (disks: vartheta is meaningless), with the counts kept.
//
// A sample's contacts are summed in a LocationSample first, which is then added to the block row
// of one or more histograms at once (the contacts of all particles and those among non-rattlers
// share their sums).
//
// Statistical errors: the weights are accumulated in one row per block of `block_samples`
// consecutive samples (block b holds samples [b B, (b+1) B) by the sample's number, so blocks do
// not depend on restarts). Errors are block jackknife errors (sphero::jackknife) over the complete
// rows; values use all rows including an incomplete last one. Blocks must outlast the correlation
// time of the contact network for the errors to be honest (choose block_samples accordingly).
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sphero/core/array_map.hpp"
#include "sphero/core/lane_math.hpp"
#include "sphero/measure/block_rows.hpp"

namespace sphero {

inline constexpr std::array<int, 3> kContactOrders = {2, 4, 6};

// Arc coordinate lambda (units of R) of the surface point at polar angle vartheta in [0, pi]:
// cap: vartheta + asin(alpha sin vartheta); flat: pi/2 + alpha - cot vartheta; left cap by mirror.
double arc_from_angle(double vartheta, double alpha);
// Polar angle vartheta in [0, pi) of the surface point with arc coordinate lambda in [0, H).
double angle_from_arc(double lambda, double alpha);
// Exact mean of exp(i m vartheta) over a stretch of the flat side, uniform per unit length,
// lambda in [lambda_lo, lambda_hi] (both on the flat side); m = 2, 4 or 6. With u = x/R,
// exp(i m vartheta) = ((u + i)/(u - i))^(m/2), integrated in a closed form free of cancellation
// (accurate to rounding for any stretch length).
std::complex<double> flat_mean_exp(int m, double lambda_lo, double lambda_hi, double alpha);

// The bin geometry of the folded surface.
class LocationBins {
 public:
  LocationBins(double alpha, int cap_bins, int flat_bins);  // Error unless alpha >= 0, bins >= 1
  double alpha() const { return alpha_; }
  int cap_bins() const { return cap_bins_; }
  int flat_bins() const { return flat_bins_; }
  std::size_t size() const { return std::size_t(2 * cap_bins_ + flat_bins_); }
  double half_perimeter() const { return pi_half_ * 2 + 2 * alpha_; }  // H = pi + 2 alpha
  double flat_begin() const { return pi_half_; }                       // lambda of the flat side
  double flat_end() const { return pi_half_ + 2 * alpha_; }
  // Edges of the bins (size() + 1 values) in lambda and in vartheta; the flat side's ends are
  // edges cap_bins and cap_bins + flat_bins, at vartheta = atan2(1, alpha) and pi - that.
  const std::vector<double>& arc_edges() const { return arc_edges_; }
  const std::vector<double>& angle_edges() const { return angle_edges_; }
  double arc_width(std::size_t k) const { return arc_edges_[k + 1] - arc_edges_[k]; }
  bool is_flat(std::size_t k) const {
    return (k >= std::size_t(cap_bins_)) & (k < std::size_t(cap_bins_ + flat_bins_));
  }
  // Bin of a point, lambda folded into [0, H) first.
  std::size_t bin_of_arc(double lambda) const;
  // lambda mod H in [0, H).
  double fold(double lambda) const;

 private:
  double alpha_;
  int cap_bins_, flat_bins_;
  double pi_half_;
  std::vector<double> arc_edges_, angle_edges_;
};

// Inline: called for every contact end.
inline double LocationBins::fold(double lambda) const {
  const double H = half_perimeter();
  // Already folded: what the general form gives, exactly (lambda <= the double below H has
  // lambda / H <= 1 - 2^-53 exactly, so the quotient rounds below 1 and its floor is 0).
  if (lambda >= 0 && lambda < H) return lambda;
  double l = lambda - H * std::floor(lambda / H);
  if (l >= H) l -= H;
  return l > 0 ? l : 0.0;
}

// The bin of a point at arc coordinate lambda and whether it is a flat one, as doubles (small
// integers, exact), for bins of half perimeter H, flat side [fb, fe], cap and flat bin counts;
// lambda folded by fold's general form (which gives the folded values too; -0 becomes +0, in the
// same bin). Selects on one comparison each, no branches: a sample's points fall on random parts
// of the surface, and a loop over points vectorises (GCC 12 vectorises no select on the & of two
// comparisons). bin_of_arc's form, and LocationSample::add_points'.
struct ArcBin {
  double bin, flat;
};
SPHERO_ALWAYS_INLINE ArcBin arc_bin(double lambda, double H, double fb, double fe, double alpha,
                                    double cap, double nf) {
  const double g = lambda - H * std::floor(lambda / H);
  const double h = g >= H ? g - H : g;
  const double l = h > 0 ? h : 0.0;
  // The part as a number: 0 right cap, 1 flat side, 2 left cap (fb <= fe).
  const double part = (l < fb ? 0.0 : 1.0) + (l < fe ? 0.0 : 1.0);
  const bool flat = part == 1.0;
  const double from = flat ? fb : 0.5 * part * fe;
  const double length = flat ? 2 * alpha : fb;  // a cap spans pi/2 = fb
  const double base = flat ? cap : 0.5 * part * (cap + nf);
  const double n = flat ? nf : cap;
  return {base + lane::clamp(std::floor((l - from) / length * n), 0.0, n - 1), flat ? 1.0 : 0.0};
}

inline std::size_t LocationBins::bin_of_arc(double lambda) const {
  return std::size_t(
      arc_bin(lambda, half_perimeter(), flat_begin(), flat_end(), alpha_, cap_bins_, flat_bins_)
          .bin);
}

struct LocationResult {
  std::vector<double> P, P_error;  // per bin; see the header comment
  std::vector<double> R, R_error;
  double P_side = 0, P_side_error = 0;
  std::array<double, 3> C{}, C_error{};  // m = 2, 4, 6
  std::array<double, 3> vartheta_m{}, vartheta_m_error{};
  double weight = 0;       // W: total weight (one per contact and particle)
  double points = 0;       // contacts added (points and stretches)
  std::size_t blocks = 0;  // complete blocks behind the errors
};

// The contact locations of one sample, summed apart from the block rows: usage clear(), then
// add_point / add_stretch for every contact seen from every particle it touches, then
// ContactLocationHistogram::add_sample. Row layout: w[nb], F[nb], W, F_total, Re Z_2, Im Z_2,
// Re Z_4, Im Z_4, Re Z_6, Im Z_6, points.
class LocationSample {
 public:
  explicit LocationSample(const LocationBins& bins);
  void clear();
  // A contact at arc coordinate lambda with weight w and force magnitude f (units: k_e / length),
  // e2 = exp(2 i vartheta) of the point (from its surface vector: no trig).
  void add_point(double lambda, std::complex<double> e2, double w, double f);
  // n point contacts in order (add_point one by one): arc coordinate lambda[k], the point's
  // surface vector (sa[k], sb[k]) in the particle frame (e2 = ContactEnd::e2 of it), force f[k],
  // weight w each.
  void add_points(std::size_t n, const double* lambda, const double* sa, const double* sb,
                  const double* f, double w);
  // A side-to-side contact: weight w spread uniformly per unit length over [lambda_lo, lambda_hi]
  // on the flat side (clamped to it); its exp(i m vartheta) is the exact mean over the stretch.
  void add_stretch(double lambda_lo, double lambda_hi, double w, double f);
  // n side-to-side contacts, [lambda_lo[k], lambda_hi[k]] with force f[k], weight w each, in
  // order (add_stretch one by one).
  void add_stretches(std::size_t n, const double* lambda_lo, const double* lambda_hi,
                     const double* f, double w);

  const LocationBins& bins() const { return bins_; }
  const std::vector<double>& row() const { return row_; }
  double weight() const;                            // W of the sample
  double flat_weight() const;                       // its part on flat sides
  std::complex<double> order(std::size_t q) const;  // Z_m, m = kContactOrders[q]

 private:
  LocationBins bins_;
  std::size_t nb_;
  std::vector<double> row_;
  double flat_weight_ = 0;
  // Scratch of add_stretches: clamped ends, whether open, the bins covered and the weight per
  // unit length, the six parts of the three means.
  struct StretchScratch {
    std::vector<double> a, b, open, first, last, scale;
    std::array<std::vector<double>, 6> z;
  } stretch_scratch_;
  // Scratch of add_points: the bins, whether flat, the six parts of exp(i m vartheta).
  struct PointScratch {
    std::vector<std::int32_t> bin;
    std::vector<double> flat;
    std::array<std::vector<double>, 6> z;
  } point_scratch_;
};

// Accumulates contact locations over samples: per sample, add_sample (one LocationSample, or the
// sum of two that hold disjoint contacts), or begin_sample then add_point / add_stretch /
// add_angle for single contacts.
class ContactLocationHistogram {
 public:
  ContactLocationHistogram(const LocationBins& bins, std::size_t block_samples);

  // Sample number `sample` (0-based count of samples; must increase) with the contacts of a (and
  // of b, unless null; a and b use this histogram's binning).
  void add_sample(long long sample, const LocationSample& a, const LocationSample* b = nullptr);

  // Starts sample number `sample` for single contacts added below.
  void begin_sample(long long sample);
  // LocationSample::add_point / add_stretch into the open sample, vartheta from lambda.
  void add_point(double lambda, double w, double f);
  void add_stretch(double lambda_lo, double lambda_hi, double w, double f);
  // Convenience: a point at polar angle vartheta (folded mod pi).
  void add_angle(double vartheta, double w, double f);

  const LocationBins& bins() const { return bins_; }
  std::size_t block_samples() const { return blocks_.block_samples; }
  long long last_sample() const { return blocks_.last_sample; }  // -1 before the first
  LocationResult result() const;

  // Full state under keys prefix + name; load refuses a different binning or block size.
  void save(ArrayMap& out, const std::string& prefix) const;
  void load(const ArrayMap& in, const std::string& prefix);

 private:
  // Row layout: that of LocationSample, then the number of samples.
  std::size_t width() const { return 2 * nb_ + 10; }
  std::vector<double> config() const;  // the binning, as saved
  std::vector<double> evaluate(const std::vector<double>& sums,
                               const std::vector<double>& ref) const;

  LocationBins bins_;
  std::size_t nb_;
  BlockRows blocks_;  // per-block sums (errors)
};

}  // namespace sphero
