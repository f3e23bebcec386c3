#include "sphero/measure/contact_location.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "sphero/core/atan2.hpp"
#include "sphero/core/error.hpp"
#include "sphero/core/lane_math.hpp"
#include "sphero/core/log1p.hpp"
#include "sphero/geometry/shape.hpp"
#include "sphero/stats/jackknife.hpp"

namespace sphero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kHalfPi = 0.5 * kPi;

// a * b without std::complex's NaN recovery (operands here are finite).
std::complex<double> mul(std::complex<double> a, std::complex<double> b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

// exp(2 i vartheta) of the direction (x, y), without trig: (x + i y)^2 / (x^2 + y^2).
std::complex<double> exp2i(double x, double y) {
  const double q = x * x + y * y;
  return {(x - y) * (x + y) / q, 2 * x * y / q};
}

// exp(2 i vartheta) of the surface point at folded arc coordinate l in [0, H) (see the header).
std::complex<double> exp2i_of_arc(double l, double alpha) {
  if (l < kHalfPi) return exp2i(alpha + std::cos(l), std::sin(l));
  if (l <= kHalfPi + 2 * alpha) return exp2i(alpha - (l - kHalfPi), 1.0);
  const double phi = l - 2 * alpha;
  return exp2i(std::cos(phi) - alpha, std::sin(phi));
}

// Means of exp(2 i k vartheta) = ((u + i)/(u - i))^k, k = 1, 2, 3 (m = 2, 4, 6), over u in
// [a, b], b > a, in closed form. With (u + i)/(u - i) = 1 + 2i/(u - i) the mean is
//   1 + sum_{j>=1} C(k, j) (2i)^j D_j / (b - a),
//   D_1 = log((b - i)/(a - i)),  D_j = (w_b^(j-1) - w_a^(j-1)) / (1 - j),  w = 1/(u - i).
// Both are free of cancellation: (b - i)/(a - i) = (1 + ab + i (b - a))/(1 + a^2) has its
// argument in (0, pi) and modulus squared (1 + b^2)/(1 + a^2), so
// log = (1/2) log1p((b - a)(b + a)/(1 + a^2)) + i atan2(b - a, 1 + ab) (the log1p argument is
// exact to rounding however short the stretch; log1p_poly and atan2_poly, which vectorise), and
// w_b^n - w_a^n = -(b - a) w_a w_b S_n with S_n = sum_{p<n} w_b^p w_a^(n-1-p), so the length
// divides out exactly and short stretches need no special treatment:
//   D_2 / (b - a) = w_a w_b,  D_3 / (b - a) = w_a w_b (w_a + w_b) / 2.
struct FlatOrders {
  double re[3], im[3];
};
SPHERO_ALWAYS_INLINE FlatOrders flat_orders(double a, double b) {
  const double len = b - a, il = 1 / len;
  const double ia = 1 / (1 + a * a), ib = 1 / (1 + b * b);
  const double war = a * ia, wai = ia, wbr = b * ib, wbi = ib;
  const double wabr = war * wbr - wai * wbi, wabi = war * wbi + wai * wbr;
  // The terms without their C(k, j): (2i) D_1/len, (2i)^2 D_2/len, (2i)^3 D_3/len.
  const double half_log = 0.5 * log1p_poly(len * (b + a) * ia);
  const double d1r = half_log * il, d1i = atan2_poly(len, 1 + a * b) * il;
  const double t1r = -2 * d1i, t1i = 2 * d1r;
  const double t2r = -4 * wabr, t2i = -4 * wabi;
  const double sr = war + wbr, si = wai + wbi;
  const double d3r = 0.5 * (wabr * sr - wabi * si), d3i = 0.5 * (wabr * si + wabi * sr);
  const double t3r = 8 * d3i, t3i = -8 * d3r;
  return {{1 + t1r, (1 + 2 * t1r) + t2r, ((1 + 3 * t1r) + 3 * t2r) + t3r},
          {t1i, 2 * t1i + t2i, (3 * t1i + 3 * t2i) + t3i}};
}

using Orders = std::array<std::complex<double>, 3>;
static_assert(kContactOrders[0] == 2 && kContactOrders[1] == 4 && kContactOrders[2] == 6);

// exp(i m vartheta), m = 2, 4, 6, as powers of exp(2 i vartheta).
Orders orders_of(std::complex<double> e2) {
  const std::complex<double> e4 = mul(e2, e2);
  return {e2, e4, mul(e4, e2)};
}

// nextafter(x, 0) of a finite x > 0, without the library call.
double next_down(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  --bits;
  std::memcpy(&x, &bits, sizeof bits);
  return x;
}

// The running sums of a row (W, F, Z_m, points) and the sample's flat weight in registers while a
// batch of contacts is added in order: the additions of add_totals, one contact after another.
struct RowTotals {
  double s[9];
  double flat;
  RowTotals(const double* r, std::size_t nb, double flat_weight) : flat(flat_weight) {
    for (int q = 0; q < 9; ++q) s[q] = r[2 * nb + std::size_t(q)];
  }
  // on_flat: 1 or 0. Adding its zero leaves the flat sum as it is: that is never -0 (it starts
  // at +0), and no branch mispredicts on the random parts of a sample's points.
  SPHERO_ALWAYS_INLINE void add(const double* z, double w, double f, double on_flat) {
    s[0] += w;
    s[1] += w * f;
    for (int q = 0; q < 6; ++q) s[2 + q] += w * z[q];
    s[8] += 1;
    flat += on_flat * w;
  }
  void store(double* r, std::size_t nb, double& flat_weight) const {
    for (int q = 0; q < 9; ++q) r[2 * nb + std::size_t(q)] = s[q];
    flat_weight = flat;
  }
};

// Adds the totals of one contact to row r: W, F, Z_m, points.
void add_totals(double* r, std::size_t nb, const Orders& z, double w, double f) {
  r[2 * nb] += w;
  r[2 * nb + 1] += w * f;
  for (std::size_t q = 0; q < kContactOrders.size(); ++q) {
    r[2 * nb + 2 + 2 * q] += w * z[q].real();
    r[2 * nb + 3 + 2 * q] += w * z[q].imag();
  }
  r[2 * nb + 8] += 1;
}

// A point contact into row r; returns whether it lies on the flat side.
bool add_point_to(const LocationBins& bins, double* r, double lambda, const Orders& z, double w,
                  double f) {
  const std::size_t nb = bins.size(), k = bins.bin_of_arc(lambda);
  r[k] += w;
  r[nb + k] += w * f;
  add_totals(r, nb, z, w, f);
  return bins.is_flat(k);
}

// The overlaps of [a, b] with bins first..last (edges e) times scale, into w_row and, times f,
// into f_row. Elementwise only, no sum across bins: it vectorises, with the same bits at any
// vector width.
void share_over_bins(const double* __restrict e, double* __restrict w_row, double* __restrict f_row,
                     std::size_t first, std::size_t last, double a, double b, double scale,
                     double f) {
  for (std::size_t k = first; k <= last; ++k) {
    const double hi = b < e[k + 1] ? b : e[k + 1], lo = a > e[k] ? a : e[k];
    const double overlap = hi - lo;
    const double sh = (overlap > 0 ? overlap : 0.0) * scale;
    w_row[k] += sh;
    f_row[k] += sh * f;
  }
}

// A stretch [a, b] of the flat side (clamped, b > a, in flat bins first..last, at weight w per
// unit length: stretch_bins) with exp(i m vartheta) averaged over it (z) into row r. The weight is
// shared by the overlaps with the bins; they add up to b - a but for the rounding of the edges,
// so it is conserved to rounding. (Normalising by the sum of the overlaps would be a chain of
// dependent additions as long as the loop.)
void add_stretch_row(const LocationBins& bins, double* r, double a, double b, std::size_t first,
                     std::size_t last, double scale, const Orders& z, double w, double f) {
  const std::size_t nb = bins.size();
  share_over_bins(bins.arc_edges().data(), r, r + nb, first, last, a, b, scale, f);
  add_totals(r, nb, z, w, f);
}

// The flat bins first..last that open stretches [a, b] (prepare_stretches) cover, as
// bin_of_arc(a) and bin_of_arc(next_down(b)) give them, and w / (b - a), for n stretches in a
// loop that vectorises; garbage for empty ones, which never read them.
void stretch_bins(std::size_t n, const LocationBins& bins, double w, const double* __restrict a,
                  const double* __restrict b, double* __restrict first, double* __restrict last,
                  double* __restrict scale) {
  const double fb = bins.flat_begin(), width = 2 * bins.alpha(), nf = bins.flat_bins();
  const double cap = bins.cap_bins(), top = nf - 1;
  for (std::size_t k = 0; k < n; ++k) {
    std::uint64_t bits;
    std::memcpy(&bits, &b[k], sizeof bits);
    bits -= 1;  // next_down(b): b > a >= fb > 0
    double below;
    std::memcpy(&below, &bits, sizeof below);
    const double i = lane::clamp(std::floor((a[k] - fb) / width * nf), 0.0, top);
    const double j = lane::clamp(std::floor((below - fb) / width * nf), 0.0, top);
    first[k] = cap + i;
    last[k] = cap + (j > i ? j : i);
    scale[k] = w / (b[k] - a[k]);
  }
}

// What a stretch contact needs before it is binned, for n stretches in a loop that vectorises
// (distinct arrays behind restrict): the stretch [a, b] clamped to the flat side and whether it is
// open (b > a; an empty one is a point at a, moved off the far end of the flat side so that it
// lands in its last bin), and the means of exp(i m vartheta) over it (flat_orders of u = x/R at
// b and a, u running opposite to lambda; garbage for empty stretches, which never read them).
void prepare_stretches(std::size_t n, double fb, double fe, double alpha,
                       const double* __restrict lambda_lo, const double* __restrict lambda_hi,
                       double* __restrict a_out, double* __restrict b_out,
                       double* __restrict open_out, double* __restrict z0, double* __restrict z1,
                       double* __restrict z2, double* __restrict z3, double* __restrict z4,
                       double* __restrict z5) {
  const double last = next_down(fe);
  for (std::size_t k = 0; k < n; ++k) {
    const double lo = lambda_lo[k], hi = lambda_hi[k];
    const double a = lane::clamp(hi < lo ? hi : lo, fb, fe);
    const double b = lane::clamp(hi < lo ? lo : hi, fb, fe);
    const bool open = b > a;
    a_out[k] = open ? a : (a < last ? a : last);
    b_out[k] = b;
    open_out[k] = open ? 1.0 : 0.0;
    const FlatOrders o = flat_orders(alpha - (b - kHalfPi), alpha - (a - kHalfPi));
    z0[k] = o.re[0], z1[k] = o.im[0], z2[k] = o.re[1], z3[k] = o.im[1];
    z4[k] = o.re[2], z5[k] = o.im[2];
  }
}

// A prepared stretch (prepare_stretches, and stretch_bins when open) into row r; returns whether
// it lies on the flat side.
bool bin_stretch(const LocationBins& bins, double* r, double a, double b, bool open,
                 const double* bin_range, double scale, const double* z, double w, double f) {
  if (!open)  // a point on the flat side
    return add_point_to(bins, r, a, orders_of(exp2i_of_arc(bins.fold(a), bins.alpha())), w, f);
  add_stretch_row(bins, r, a, b, std::size_t(bin_range[0]), std::size_t(bin_range[1]), scale,
                  {{{z[0], z[1]}, {z[2], z[3]}, {z[4], z[5]}}}, w, f);
  return true;
}

// What a point contact needs before it is binned, for n points in a loop that vectorises: its bin
// and whether that is a flat one (arc_bin), and exp(i m vartheta), m = 2, 4, 6, from its surface
// vector (sa, sb) as ContactEnd::e2 and orders_of compute them.
void prepare_points(std::size_t n, const LocationBins& bins, const double* __restrict lambda,
                    const double* __restrict sa, const double* __restrict sb,
                    std::int32_t* __restrict bin, double* __restrict flat, double* __restrict z0,
                    double* __restrict z1, double* __restrict z2, double* __restrict z3,
                    double* __restrict z4, double* __restrict z5) {
  const double H = bins.half_perimeter(), fb = bins.flat_begin(), fe = bins.flat_end();
  const double alpha = bins.alpha(), cap = bins.cap_bins(), nf = bins.flat_bins();
  for (std::size_t k = 0; k < n; ++k) {
    const ArcBin b = arc_bin(lambda[k], H, fb, fe, alpha, cap, nf);
    bin[k] = std::int32_t(b.bin), flat[k] = b.flat;
    const double x = sa[k], y = sb[k], q = x * x + y * y;
    const double e2r = (x - y) * (x + y) / q, e2i = 2 * x * y / q;
    const double e4r = e2r * e2r - e2i * e2i, e4i = e2r * e2i + e2i * e2r;
    z0[k] = e2r, z1[k] = e2i, z2[k] = e4r, z3[k] = e4i;
    z4[k] = e4r * e2r - e4i * e2i, z5[k] = e4r * e2i + e4i * e2r;
  }
}

// Eight doubles (one AVX-512 register; two or four elsewhere, with the same operations). No
// function takes or returns one: without AVX-512 that changes the ABI, which GCC warns of.
typedef double Lanes8 __attribute__((vector_size(64)));

// The flat bins' shares of n prepared stretches (open: the overlap of [a, b] with the bin times
// scale, in bins first..last; empty: w in the bin first = last), into w_row and, times f, into
// f_row: what share_over_bins and add_point_to add one stretch after another, bin by bin in the
// same order, with 32 bins' sums held in registers over all stretches. (Carried through memory
// from one stretch to the next at shifting offsets, each sum had waited for the last store.)
void share_stretches(const LocationBins& bins, double* w_row, double* f_row, std::size_t n,
                     const double* a, const double* b, const double* open, const double* first,
                     const double* last, const double* scale, const double* f, double w) {
  constexpr std::size_t kGroups = 4, kWidth = 8 * kGroups;
  const std::size_t lo = std::size_t(bins.cap_bins()), hi = lo + std::size_t(bins.flat_bins());
  const double* e = bins.arc_edges().data();
  // v - zero: v in every lane, bit for bit (x - +0 is x for every x, -0 and NaN included).
  const Lanes8 zero = {0, 0, 0, 0, 0, 0, 0, 0}, vw = w - zero;
  for (std::size_t g = lo; g < hi; g += kWidth) {
    // Lanes past the flat side get bin index -1, which no stretch covers.
    Lanes8 bin[kGroups], el[kGroups], eh[kGroups], sw[kGroups], sf[kGroups];
    for (std::size_t q = 0; q < kGroups; ++q)
      for (std::size_t l = 0; l < 8; ++l) {
        const std::size_t k = g + 8 * q + l;
        const bool in = k < hi;
        bin[q][l] = in ? double(k) : -1.0;
        el[q][l] = in ? e[k] : 0.0, eh[q][l] = in ? e[k + 1] : 0.0;
        sw[q][l] = in ? w_row[k] : 0.0, sf[q][l] = in ? f_row[k] : 0.0;
      }
    for (std::size_t s = 0; s < n; ++s) {
      const Lanes8 va = a[s] - zero, vb = b[s] - zero, vs = scale[s] - zero, vf = f[s] - zero;
      const Lanes8 v0 = first[s] - zero, v1 = last[s] - zero;
      const bool is_open = open[s] != 0.0;
      for (std::size_t q = 0; q < kGroups; ++q) {
        const Lanes8 top = vb < eh[q] ? vb : eh[q], bottom = va > el[q] ? va : el[q];
        const Lanes8 overlap = top - bottom;
        const Lanes8 sh = is_open ? (overlap > zero ? overlap : zero) * vs : vw;
        const auto covered = (bin[q] >= v0) & (bin[q] <= v1);
        sw[q] = covered ? sw[q] + sh : sw[q];
        sf[q] = covered ? sf[q] + sh * vf : sf[q];
      }
    }
    for (std::size_t q = 0; q < kGroups; ++q)
      for (std::size_t l = 0; l < 8; ++l) {
        const std::size_t k = g + 8 * q + l;
        if (k < hi) w_row[k] = sw[q][l], f_row[k] = sf[q][l];
      }
  }
}

// A stretch contact into row r; returns whether it lies on the flat side. The same functions as
// add_stretches, for one stretch.
bool add_stretch_to(const LocationBins& bins, double* r, double lambda_lo, double lambda_hi,
                    double w, double f) {
  double a, b, open, z[6], range[2], scale;
  prepare_stretches(1, bins.flat_begin(), bins.flat_end(), bins.alpha(), &lambda_lo, &lambda_hi, &a,
                    &b, &open, &z[0], &z[1], &z[2], &z[3], &z[4], &z[5]);
  stretch_bins(1, bins, w, &a, &b, &range[0], &range[1], &scale);
  return bin_stretch(bins, r, a, b, open != 0.0, range, scale, z, w, f);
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
  if (m != 2 && m != 4 && m != 6) throw Error("contact location: C_m needs m = 2, 4 or 6");
  // u = x/R on the (folded, upper) flat side.
  double a = alpha - (lambda_hi - kHalfPi), b = alpha - (lambda_lo - kHalfPi);
  if (a > b) std::swap(a, b);
  const std::size_t q = std::size_t(m / 2 - 1);
  if (!(b > a)) return orders_of(exp2i(a, 1.0))[q];  // a point
  const FlatOrders z = flat_orders(a, b);
  return {z.re[q], z.im[q]};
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

LocationSample::LocationSample(const LocationBins& bins)
    : bins_(bins), nb_(bins.size()), row_(2 * nb_ + 9, 0.0) {}

void LocationSample::clear() {
  std::fill(row_.begin(), row_.end(), 0.0);
  flat_weight_ = 0;
}

void LocationSample::add_point(double lambda, std::complex<double> e2, double w, double f) {
  if (add_point_to(bins_, row_.data(), lambda, orders_of(e2), w, f)) flat_weight_ += w;
}

void LocationSample::add_stretch(double lambda_lo, double lambda_hi, double w, double f) {
  if (add_stretch_to(bins_, row_.data(), lambda_lo, lambda_hi, w, f)) flat_weight_ += w;
}

// Points and stretches are prepared and added in chunks whose scratch stays in the L1 cache: a
// sample comes many steps after the last, and scratch sized for all of it (some 300 KB at
// N = 1024) was cold each time.
constexpr std::size_t kChunk = 256;

void LocationSample::add_points(std::size_t n, const double* lambda, const double* sa,
                                const double* sb, const double* f, double w) {
  // The maths for a chunk first (prepare_points), then its sums in order: the bits of add_point
  // one by one.
  PointScratch& t = point_scratch_;
  t.bin.resize(kChunk), t.flat.resize(kChunk);
  for (std::vector<double>& v : t.z) v.resize(kChunk);
  double* r = row_.data();
  RowTotals totals(r, nb_, flat_weight_);
  for (std::size_t c = 0; c < n; c += kChunk) {
    const std::size_t m = std::min(kChunk, n - c);
    prepare_points(m, bins_, lambda + c, sa + c, sb + c, t.bin.data(), t.flat.data(), t.z[0].data(),
                   t.z[1].data(), t.z[2].data(), t.z[3].data(), t.z[4].data(), t.z[5].data());
    for (std::size_t k = 0; k < m; ++k) {
      const std::size_t b = std::size_t(t.bin[k]);
      r[b] += w;
      r[nb_ + b] += w * f[c + k];
      const double z[6] = {t.z[0][k], t.z[1][k], t.z[2][k], t.z[3][k], t.z[4][k], t.z[5][k]};
      totals.add(z, w, f[c + k], t.flat[k]);
    }
  }
  totals.store(r, nb_, flat_weight_);
}

void LocationSample::add_stretches(std::size_t n, const double* lambda_lo, const double* lambda_hi,
                                   const double* f, double w) {
  // For a chunk the maths first (prepare_stretches), then the totals in order and the bins'
  // shares bin by bin in order (share_stretches): the bits of add_stretch one by one
  // (bin_stretch).
  StretchScratch& t = stretch_scratch_;
  for (std::vector<double>* v : {&t.a, &t.b, &t.open, &t.first, &t.last, &t.scale})
    v->resize(kChunk);
  for (std::vector<double>& v : t.z) v.resize(kChunk);
  double* r = row_.data();
  RowTotals totals(r, nb_, flat_weight_);
  for (std::size_t c = 0; c < n; c += kChunk) {
    const std::size_t m = std::min(kChunk, n - c);
    const double* fc = f + c;
    prepare_stretches(m, bins_.flat_begin(), bins_.flat_end(), bins_.alpha(), lambda_lo + c,
                      lambda_hi + c, t.a.data(), t.b.data(), t.open.data(), t.z[0].data(),
                      t.z[1].data(), t.z[2].data(), t.z[3].data(), t.z[4].data(), t.z[5].data());
    stretch_bins(m, bins_, w, t.a.data(), t.b.data(), t.first.data(), t.last.data(),
                 t.scale.data());
    for (std::size_t k = 0; k < m; ++k) {
      if (t.open[k] != 0.0) {
        const double z[6] = {t.z[0][k], t.z[1][k], t.z[2][k], t.z[3][k], t.z[4][k], t.z[5][k]};
        totals.add(z, w, fc[k], 1.0);
        continue;
      }
      // An empty stretch is a point (bin_stretch): its bin as first = last for the shares.
      const Orders o = orders_of(exp2i_of_arc(bins_.fold(t.a[k]), bins_.alpha()));
      const std::size_t bin = bins_.bin_of_arc(t.a[k]);
      const bool flat = bins_.is_flat(bin);
      t.first[k] = t.last[k] = double(bin);
      if (!flat) {  // disks: off the flat side, where share_stretches does not add
        r[bin] += w;
        r[nb_ + bin] += w * fc[k];
      }
      const double z[6] = {o[0].real(), o[0].imag(), o[1].real(),
                           o[1].imag(), o[2].real(), o[2].imag()};
      totals.add(z, w, fc[k], flat ? 1.0 : 0.0);
    }
    share_stretches(bins_, r, r + nb_, m, t.a.data(), t.b.data(), t.open.data(), t.first.data(),
                    t.last.data(), t.scale.data(), fc, w);
  }
  totals.store(r, nb_, flat_weight_);
}

double LocationSample::weight() const {
  return row_[2 * nb_];
}
double LocationSample::flat_weight() const {
  return flat_weight_;
}
std::complex<double> LocationSample::order(std::size_t q) const {
  return {row_[2 * nb_ + 2 + 2 * q], row_[2 * nb_ + 3 + 2 * q]};
}

ContactLocationHistogram::ContactLocationHistogram(const LocationBins& bins,
                                                   std::size_t block_samples)
    : bins_(bins), nb_(bins.size()), blocks_(width(), block_samples, "contact location") {}

void ContactLocationHistogram::begin_sample(long long sample) {
  blocks_.begin_sample(sample);
}

void ContactLocationHistogram::add_sample(long long sample, const LocationSample& a,
                                          const LocationSample* b) {
  for (const LocationSample* x : {&a, b})
    if (x && (x->bins().size() != nb_ || x->bins().alpha() != bins_.alpha()))
      throw Error("contact location: a sample of another binning");
  blocks_.begin_sample(sample);
  double* r = blocks_.current.data();
  const double* pa = a.row().data();
  const std::size_t n = a.row().size();
  if (b) {
    const double* pb = b->row().data();
    for (std::size_t k = 0; k < n; ++k) r[k] += pa[k] + pb[k];
  } else {
    for (std::size_t k = 0; k < n; ++k) r[k] += pa[k];
  }
}

void ContactLocationHistogram::add_point(double lambda, double w, double f) {
  double* r = blocks_.open_row("a contact");
  add_point_to(bins_, r, lambda, orders_of(exp2i_of_arc(bins_.fold(lambda), bins_.alpha())), w, f);
}

void ContactLocationHistogram::add_stretch(double lambda_lo, double lambda_hi, double w, double f) {
  add_stretch_to(bins_, blocks_.open_row("a contact"), lambda_lo, lambda_hi, w, f);
}

void ContactLocationHistogram::add_angle(double vartheta, double w, double f) {
  double v = std::fmod(vartheta, kPi);
  if (v < 0) v += kPi;
  add_point(arc_from_angle(v, bins_.alpha()), w, f);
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
  const BlockRows::Estimate est =
      blocks_.estimate([this](const std::vector<double>& s, const std::vector<double>& ref) {
        return evaluate(s, ref);
      });
  const std::vector<double>&sums = est.sums, &value = est.value, &error = est.error;
  const std::size_t complete = est.complete;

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
  res.blocks = complete;
  return res;
}

std::vector<double> ContactLocationHistogram::config() const {
  return {bins_.alpha(), double(bins_.cap_bins()), double(bins_.flat_bins()),
          double(blocks_.block_samples)};
}

void ContactLocationHistogram::save(ArrayMap& out, const std::string& prefix) const {
  blocks_.save(out, prefix, config());
  out[prefix + "arc_edges"] = bins_.arc_edges();
  out[prefix + "angle_edges"] = bins_.angle_edges();
}

void ContactLocationHistogram::load(const ArrayMap& in, const std::string& prefix) {
  blocks_.load(in, prefix, config(), "alpha, cap_bins, flat_bins, block_samples");
}

}  // namespace sphero
