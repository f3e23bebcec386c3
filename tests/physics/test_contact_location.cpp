#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <numeric>
#include <vector>

#include "random_configs.hpp"
#include "same_bits.hpp"
#include "sphero/core/error.hpp"
#include "sphero/geometry/shape.hpp"
#include "sphero/geometry/spine_geometry.hpp"
#include "sphero/measure/contact_analysis.hpp"
#include "sphero/measure/contact_location.hpp"
#include "sphero/measure/contact_measurement.hpp"

namespace sphero {
namespace {

constexpr double kHalfPi = 0.5 * kPi;

// Surface point at polar angle v in [0, pi] of a spherocylinder with R = 1, A = alpha, from the
// intersection of the ray with the boundary (independent of the code under test).
void surface_point(double v, double alpha, double& x, double& y) {
  const double c = std::cos(v), s = std::sin(v), vf = std::atan2(1.0, alpha);
  double r;
  if (v <= vf)
    r = alpha * c + std::sqrt(1 - alpha * alpha * s * s);  // right cap, centre (alpha, 0)
  else if (v >= kPi - vf)
    r = -alpha * c + std::sqrt(1 - alpha * alpha * s * s);  // left cap
  else
    r = 1 / s;  // flat side y = 1
  x = r * c;
  y = r * s;
}

TEST(LocationBins, FlatSideGetsItsOwnBinsWithEdgesAtItsEnds) {
  for (const double alpha : {1e-6, 0.01, 0.5, 4.0}) {
    const LocationBins b(alpha, 7, 5);
    ASSERT_EQ(b.size(), 19u);
    const std::vector<double>& ae = b.angle_edges();
    // The flat side spans pi/2 -+ atan(alpha) = [atan(1/alpha), pi - atan(1/alpha)].
    EXPECT_NEAR(ae[7], kHalfPi - std::atan(alpha), 1e-15) << alpha;
    EXPECT_NEAR(ae[12], kHalfPi + std::atan(alpha), 1e-15) << alpha;
    EXPECT_EQ(ae.front(), 0.0);
    EXPECT_EQ(ae.back(), kPi);
    for (std::size_t k = 0; k + 1 < ae.size(); ++k)
      EXPECT_LT(ae[k], ae[k + 1]) << alpha << " " << k;
    double total = 0, flat = 0;
    for (std::size_t k = 0; k < b.size(); ++k) {
      total += b.arc_width(k);
      if (b.is_flat(k)) {
        flat += b.arc_width(k);
        EXPECT_NEAR(b.arc_width(k), 2 * alpha / 5, 1e-15);
      } else {
        EXPECT_NEAR(b.arc_width(k), kHalfPi / 7, 1e-15);
      }
    }
    EXPECT_NEAR(total, kPi + 2 * alpha, 1e-14);
    // Flat share of the perimeter: 1 / (1 + pi / (2 alpha)).
    EXPECT_NEAR(flat / total, 1 / (1 + kPi / (2 * alpha)), 1e-12);
    const Shape shape{0.5, 0.5 * alpha};
    EXPECT_NEAR(flat / total, shape.flat_fraction(), 1e-12);
  }
  const LocationBins small(0.01, 4, 4);
  EXPECT_NEAR(small.flat_end() - small.flat_begin(), 0.02, 1e-15);
  EXPECT_THROW(LocationBins(-1, 4, 4), Error);
  EXPECT_THROW(LocationBins(1, 0, 4), Error);
}

// fold() returns an arc in [0, H) as it is, without the general form's floor; both must agree
// there, up to the double just below H (whose quotient by H must still round below 1).
TEST(LocationBins, FoldKeepsArcsBelowTheHalfPerimeterAsTheGeneralFormDoes) {
  test::Rng rng(11);
  for (const double alpha : {1e-6, 0.01, 0.5, 1.0, kPi / 2, 2.0, 4.0, 7.3}) {
    const LocationBins b(alpha, 7, 5);
    const double H = b.half_perimeter();
    std::vector<double> arcs = {0.0,
                                1e-300,
                                b.flat_begin(),
                                b.flat_end(),
                                0.75 * H,
                                std::nextafter(H, 0.0),
                                std::nextafter(std::nextafter(H, 0.0), 0.0)};
    for (int k = 0; k < 1000; ++k) arcs.push_back(H * rng.uniform());
    for (int k = 0; k < 1000; ++k) arcs.push_back(H * (1 - std::ldexp(rng.uniform(), -40)));
    for (const double l : arcs) {
      if (!(l < H)) continue;
      ASSERT_LT(std::floor(l / H), 1.0) << alpha << " " << l;  // the general form: l - H * 0
      EXPECT_EQ(b.fold(l), l) << alpha << " " << l;
      // The bin by formula lies between its edges (to rounding at an edge).
      const std::size_t k = b.bin_of_arc(l);
      ASSERT_LT(k, b.size());
      EXPECT_GE(l, b.arc_edges()[k] - 1e-12) << alpha << " " << l;
      EXPECT_LE(l, b.arc_edges()[k + 1] + 1e-12) << alpha << " " << l;
    }
    EXPECT_EQ(b.bin_of_arc(std::nextafter(H, 0.0)), b.size() - 1) << alpha;
    EXPECT_EQ(b.fold(H), 0.0) << alpha;
    EXPECT_NEAR(b.fold(H + 0.25), 0.25, 1e-12) << alpha;
    EXPECT_NEAR(b.fold(-0.25), H - 0.25, 1e-12) << alpha;
  }
}

TEST(LocationBins, ArcFormulaMatchesTheMeasuredLengthOfTheSurface) {
  for (const double alpha : {0.01, 0.5, 1.0, 4.0}) {
    const int K = 200000;
    double len = 0, px, py;
    surface_point(0, alpha, px, py);
    for (int k = 1; k <= K; ++k) {
      const double v = kPi * k / K;
      double x, y;
      surface_point(v, alpha, x, y);
      len += std::hypot(x - px, y - py);
      px = x, py = y;
      if (k % 5000 == 0) {
        EXPECT_NEAR(arc_from_angle(v, alpha), len, 2e-7) << alpha << " v=" << v;
        EXPECT_NEAR(angle_from_arc(arc_from_angle(v, alpha), alpha), v < kPi ? v : 0, 1e-12);
      }
    }
  }
}

TEST(ContactLocation, UniformPerUnitLengthGivesOneInEveryBin) {
  for (const double alpha : {0.01, 0.5, 1.0, 4.0}) {
    const LocationBins bins(alpha, 9, 6);
    ContactLocationHistogram h(bins, 10);
    h.begin_sample(0);
    const double H = bins.half_perimeter();
    const int M = 400000;
    for (int k = 0; k < M; ++k) h.add_point((k + 0.5) * H / M, 1.0, 1.0);
    const LocationResult r = h.result();
    double integral = 0;
    for (std::size_t k = 0; k < bins.size(); ++k) {
      // A grid of M points puts within one point of M dlambda / H into each bin.
      const double expected = M * bins.arc_width(k) / H;
      EXPECT_NEAR(r.P[k], 1.0, 1.0 / expected + 1e-12) << alpha << " bin " << k;
      integral += r.P[k] * bins.arc_width(k) / H;
    }
    EXPECT_NEAR(integral, 1.0, 1e-12);
    EXPECT_NEAR(r.P_side, 1 / (1 + kPi / (2 * alpha)), 2.0 / M);
  }
}

TEST(ContactLocation, IntegralOfPOverThePerimeterIsOneForAnyInput) {
  const LocationBins bins(2.0, 10, 7);
  ContactLocationHistogram h(bins, 4);
  test::Rng rng(3);
  for (int s = 0; s < 10; ++s) {
    h.begin_sample(s);
    for (int k = 0; k < 50; ++k) {
      const double l = std::pow(rng.uniform(), 3) * bins.half_perimeter(), w = 1 + rng.uniform();
      h.add_point(l, w, 1);
    }
    const double lo = bins.flat_begin() + rng.uniform(), hi = bins.flat_begin() + 3 * rng.uniform();
    h.add_stretch(lo, hi, 2.5, 1);
  }
  const LocationResult r = h.result();
  double integral = 0;
  for (std::size_t k = 0; k < bins.size(); ++k)
    integral += r.P[k] * bins.arc_width(k) / bins.half_perimeter();
  EXPECT_NEAR(integral, 1.0, 1e-13);
}

// Uniform per unit length, exactly: a fine midpoint grid on the caps, and the flat side as one
// stretch (its exact mean of exp(i m vartheta)) with weight proportional to its length.
LocationResult uniform_surface(double alpha) {
  const LocationBins bins(alpha, 10, 10);
  ContactLocationHistogram h(bins, 1);
  h.begin_sample(0);
  const double H = bins.half_perimeter(), flat = 2 * alpha / H;
  const int M = 50000;
  for (int k = 0; k < M; ++k) {
    const double phi = (k + 0.5) * kHalfPi / M;
    h.add_point(phi, (1 - flat) / (2 * M), 1.0);
    h.add_point(bins.flat_end() + phi, (1 - flat) / (2 * M), 1.0);
  }
  h.add_stretch(bins.flat_begin(), bins.flat_end(), flat, 1.0);
  return h.result();
}

TEST(ContactLocation, UniformSurfaceGivesTheGeometricContactOrder) {
  // SPEC section 2: contacts uniform per unit length give C2 = 0.088, 0.167, 0.313, 0.510 at
  // alpha = 0.5, 1, 2, 4 and C4 = 0.163 at alpha = 4.
  const double alphas[4] = {0.5, 1, 2, 4}, c2[4] = {0.088, 0.167, 0.313, 0.510};
  for (int a = 0; a < 4; ++a) {
    const LocationResult r = uniform_surface(alphas[a]);
    EXPECT_NEAR(r.C[0], c2[a], 0.0005) << alphas[a];
    // The director of m = 2 points at the tips: vartheta_2 = pi, i.e. 0 modulo pi.
    EXPECT_NEAR(std::abs(std::remainder(r.vartheta_m[0], kPi)), 0, 1e-9) << alphas[a];
    for (std::size_t k = 0; k < r.P.size(); ++k)
      EXPECT_NEAR(r.P[k], 1.0, 1e-9) << alphas[a] << " " << k;
    EXPECT_NEAR(r.P_side, 1 / (1 + kPi / (2 * alphas[a])), 1e-12);
  }
  EXPECT_NEAR(uniform_surface(4).C[1], 0.163, 0.0005);
  // The same with the flat side as a grid of points instead of one stretch.
  const LocationBins bins(4.0, 10, 10);
  ContactLocationHistogram h(bins, 1);
  h.begin_sample(0);
  const int M = 100000;
  for (int k = 0; k < M; ++k) h.add_point((k + 0.5) * bins.half_perimeter() / M, 1, 1);
  const LocationResult g = h.result(), s = uniform_surface(4);
  for (std::size_t q = 0; q < 3; ++q) EXPECT_NEAR(g.C[q], s.C[q], 1e-8) << q;
}

// exp(i m vartheta) averaged over the flat side u = x/R in [ua, ub], vartheta = atan2(1, u), by
// composite Simpson.
std::complex<double> simpson_flat_mean(int m, double ua, double ub) {
  const int K = 20000;
  std::complex<double> s(0, 0);
  for (int k = 0; k <= K; ++k) {
    const double u = ua + (ub - ua) * k / K;
    const double w = (k == 0 || k == K) ? 1 : (k % 2 ? 4 : 2);
    s += w * std::polar(1.0, m * std::atan2(1.0, u));
  }
  return s / (3.0 * K);
}

TEST(ContactLocation, StretchMeanOfExpImVarthetaIsExact) {
  const double alpha = 4;
  const double fb = kHalfPi;  // flat side begins at lambda = pi/2; u = alpha - (lambda - pi/2)
  const double stretches[][2] = {{0, 8}, {0.3, 2.9}, {5.0, 5.04}, {6.0, 6.0000001}, {7.9, 8}};
  for (const auto& st : stretches) {
    for (const int m : {2, 4, 6}) {
      const std::complex<double> exact = flat_mean_exp(m, fb + st[0], fb + st[1], alpha);
      const std::complex<double> ref = simpson_flat_mean(m, alpha - st[1], alpha - st[0]);
      EXPECT_NEAR(exact.real(), ref.real(), 1e-11) << m << " [" << st[0] << ", " << st[1] << "]";
      EXPECT_NEAR(exact.imag(), ref.imag(), 1e-11) << m << " [" << st[0] << ", " << st[1] << "]";
    }
  }
  EXPECT_THROW(flat_mean_exp(3, fb, fb + 1, alpha), Error);
}

TEST(ContactLocation, StretchMeanOfExp2iVarthetaMatchesTheClosedFormInLongDouble) {
  // <exp(2 i vartheta)> over u in [a, b] is 1 + 2i D_1/(b - a), D_1 = (1/2) ln((1 + b^2)/(1 + a^2))
  // + i atan2(b - a, 1 + ab), here in long double, for long, short and tiny stretches.
  test::Rng rng(41);
  double worst = 0;
  for (const double alpha : {0.3, 1.0, 4.0}) {
    const LocationBins bins(alpha, 4, 4);
    for (int k = 0; k < 20000; ++k) {
      const double lo = bins.flat_begin() + 2 * alpha * rng.uniform();
      const double scale = k % 3 == 0 ? std::pow(10.0, -12 * rng.uniform()) : 1.0;
      const double len = scale * 2 * alpha * rng.uniform();
      const double hi = std::min(lo + len, bins.flat_end());
      if (!(hi > lo)) continue;
      const long double a = alpha - (hi - kHalfPi), b = alpha - (lo - kHalfPi);
      const long double L = b - a;
      const long double dr = 0.5L * std::log1p((b - a) * (b + a) / (1 + a * a));
      const long double di = std::atan2(L, 1 + a * b);
      const std::complex<double> got = flat_mean_exp(2, lo, hi, alpha);
      worst = std::max(worst, double(std::abs(got.real() - (1 - 2 * di / L))));
      worst = std::max(worst, double(std::abs(got.imag() - 2 * dr / L)));
    }
  }
  EXPECT_LT(worst, 2e-14);
}

// Several binnings (one group of bins or several, disks), a weight other than 1, and a row that
// holds points already (the stretches' sums start from them).
TEST(ContactLocation, StretchesAddedTogetherGiveTheBitsOfStretchesAddedOneByOne) {
  struct Binning {
    double alpha;
    int cap, flat;
  };
  for (const Binning& g :
       {Binning{2.0, 5, 7}, Binning{4.0, 45, 30}, Binning{0.7, 3, 70}, Binning{0.0, 4, 3}}) {
    for (const double w : {1.0, 0.37}) {
      const LocationBins bins(g.alpha, g.cap, g.flat);
      LocationSample together(bins), one_by_one(bins);
      test::Rng rng(43);
      const double span = 2 * g.alpha + 1;  // beyond the flat side on both ends
      const auto u = [&] { return rng.uniform(-0.5, span - 0.5); };
      for (int k = 0; k < 50; ++k) {
        const double at = rng.uniform(0, bins.half_perimeter());
        for (LocationSample* s : {&together, &one_by_one}) s->add_point(at, {0.6, 0.8}, w, 1.5);
      }
      std::vector<double> lo, hi, f;
      for (int k = 0; k < 500; ++k) {
        const double a = bins.flat_begin() + u();
        const double b = k % 7 == 0 ? a : bins.flat_begin() + u();  // points, reversed stretches
        lo.push_back(a), hi.push_back(b), f.push_back(0.5 + u());
        one_by_one.add_stretch(a, b, w, f.back());
      }
      together.add_stretches(lo.size(), lo.data(), hi.data(), f.data(), w);
      EXPECT_TRUE(test::same_bits(together.row(), one_by_one.row())) << g.alpha << " " << w;
      EXPECT_EQ(together.flat_weight(), one_by_one.flat_weight());
      if (g.alpha > 0) {
        EXPECT_GT(together.flat_weight(), 500 * w);
      }
    }
  }
}

// Points on every part of the surface, at the parts' ends, folded from outside [0, H), against
// add_point one by one with exp(2 i vartheta) from the same surface vectors.
TEST(ContactLocation, PointsAddedTogetherGiveTheBitsOfPointsAddedOneByOne) {
  for (const double alpha : {0.0, 0.25, 4.0}) {
    const LocationBins bins(alpha, 45, 30);
    const double H = bins.half_perimeter();
    for (const double w : {1.0, 0.37}) {
      LocationSample together(bins), one_by_one(bins);
      test::Rng rng(44);
      std::vector<double> arc, sa, sb, f;
      // -1e-300 folds to H, which is 0 again.
      for (const double at : {0.0, -0.0, bins.flat_begin(), bins.flat_end(), H, -H, 2 * H, -1e-300,
                              std::nextafter(H, 0.0)})
        arc.push_back(at);
      for (int k = 0; k < 2000; ++k) arc.push_back(rng.uniform(-H, 2 * H));
      for (std::size_t k = 0; k < arc.size(); ++k) {
        const double t = rng.uniform(0, 2 * kPi);
        sa.push_back(rng.uniform(0.5, 5) * std::cos(t)), sb.push_back(std::sin(t));
        f.push_back(rng.uniform(0.1, 3));
        ContactEnd e;
        e.sa = sa.back(), e.sb = sb.back();
        one_by_one.add_point(arc[k], e.e2(), w, f.back());
      }
      together.add_points(arc.size(), arc.data(), sa.data(), sb.data(), f.data(), w);
      EXPECT_TRUE(test::same_bits(together.row(), one_by_one.row())) << alpha << " " << w;
      EXPECT_EQ(together.flat_weight(), one_by_one.flat_weight());
      if (alpha > 0) {
        EXPECT_GT(together.flat_weight(), 0.0);
      }
    }
  }
}

// Random stretches, reversed ones and ones reaching past the flat side included, against shares
// computed here from the bin edges alone: every flat bin gets w times its overlap with the
// clamped stretch over the stretch's length (the binning finds the bins by formula, not by the
// edges), the force row w f times that, and nothing lands off the flat side.
TEST(ContactLocation, RandomStretchesShareTheirWeightByOverlapWithEveryFlatBin) {
  test::Rng rng(77);
  for (const double alpha : {0.3, 1.0, 4.0}) {
    const LocationBins bins(alpha, 6, 13);
    const std::vector<double>& e = bins.arc_edges();
    const std::size_t nb = bins.size();
    for (int t = 0; t < 200; ++t) {
      LocationSample sample(bins);
      const double lo = bins.flat_begin() + rng.uniform(-0.3, 2 * alpha + 0.3);
      const double hi = bins.flat_begin() + rng.uniform(-0.3, 2 * alpha + 0.3);
      const double w = rng.uniform(0.5, 2), f = rng.uniform(0.1, 3);
      sample.add_stretch(lo, hi, w, f);
      const double a = std::clamp(std::min(lo, hi), bins.flat_begin(), bins.flat_end());
      const double b = std::clamp(std::max(lo, hi), bins.flat_begin(), bins.flat_end());
      if (!(b > a)) continue;  // a point
      const std::vector<double>& r = sample.row();
      for (std::size_t k = 0; k < nb; ++k) {
        const double overlap =
            bins.is_flat(k) ? std::max(0.0, std::min(b, e[k + 1]) - std::max(a, e[k])) : 0.0;
        EXPECT_NEAR(r[k], w * overlap / (b - a), 1e-13) << alpha << " bin " << k;
        EXPECT_NEAR(r[nb + k], w * f * overlap / (b - a), 1e-12) << alpha << " bin " << k;
      }
      EXPECT_NEAR(std::accumulate(r.begin(), r.begin() + long(nb), 0.0), w, 1e-13);
      EXPECT_EQ(sample.flat_weight(), w);
    }
  }
}

TEST(ContactLocation, StretchWeightIsSharedByOverlapWithTheFlatBins) {
  const LocationBins bins(1.0, 3, 4);  // flat bins of arc 0.5
  ContactLocationHistogram h(bins, 1);
  h.begin_sample(0);
  h.add_stretch(bins.flat_begin() + 0.25, bins.flat_begin() + 1.25, 1.0, 1.0);
  const LocationResult r = h.result();
  const double H = bins.half_perimeter(), share[4] = {0.25, 0.5, 0.25, 0};
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(r.P[3 + std::size_t(k)], share[k] * H / 0.5, 1e-13) << k;
  EXPECT_EQ(r.P[0], 0.0);
  EXPECT_NEAR(r.P_side, 1.0, 1e-15);
}

TEST(ContactLocation, ForceRatioComparesBinMeansWithTheOverallMean) {
  const LocationBins bins(2.0, 6, 4);
  ContactLocationHistogram h(bins, 1);
  h.begin_sample(0);
  const double H = bins.half_perimeter();
  const int M = 100000;
  // Uniform per unit length, force 2 on the flat side and 1 on the caps; the left cap is empty.
  for (int k = 0; k < M; ++k) {
    const double l = (k + 0.5) * bins.flat_end() / M;
    h.add_point(l, 1.0, l < bins.flat_begin() ? 1.0 : 2.0);
  }
  const LocationResult r = h.result();
  const double fflat = 2 * 2.0 / bins.flat_end();  // weight share of the flat side
  const double mean = 2 * fflat + (1 - fflat);
  for (std::size_t k = 0; k < bins.size(); ++k) {
    if (k < 6) {
      EXPECT_NEAR(r.R[k], 1 / mean, 1e-3) << k;
    }
    if (bins.is_flat(k)) {
      EXPECT_NEAR(r.R[k], 2 / mean, 1e-3) << k;
    }
    if (k >= 10) {
      EXPECT_TRUE(std::isnan(r.R[k])) << k;  // empty bin: mean force undefined
      EXPECT_EQ(r.P[k], 0.0) << k;           // but a probability of zero
    }
  }
  (void)H;
}

TEST(ContactLocation, StatisticalIsotropicContactsAreFlatByChiSquaredWithBlockErrors) {
  const LocationBins bins(1.0, 20, 20);
  const std::size_t nb = bins.size();
  ContactLocationHistogram h(bins, 10);
  test::Rng rng(2024);
  const int samples = 1000, per = 200;
  for (int s = 0; s < samples; ++s) {
    h.begin_sample(s);
    for (int k = 0; k < per; ++k) h.add_point(rng.uniform(0, bins.half_perimeter()), 1.0, 1.0);
  }
  const LocationResult r = h.result();
  ASSERT_EQ(r.blocks, 100u);
  double chi2 = 0, ratio = 0;
  const double n = double(samples) * per;
  for (std::size_t k = 0; k < nb; ++k) {
    chi2 += std::pow((r.P[k] - 1) / r.P_error[k], 2);
    // Independent contacts: var P_k = (H / dlambda_k)^2 p (1 - p) / n, p = dlambda_k / H.
    const double p = bins.arc_width(k) / bins.half_perimeter();
    ratio += r.P_error[k] * r.P_error[k] / ((1 - p) / (p * n)) / double(nb);
  }
  // chi^2 with nb degrees of freedom: mean nb, sd sqrt(2 nb), a bit wider (x 1.2) for errors
  // estimated from 100 blocks; 5 of those sd above. Below, nb - 5 sqrt(2 nb) 1.2 would be negative
  // (no test): the Wilson-Hilferty quantile of chi^2, nb (1 - 2/(9 nb) - z sqrt(2/(9 nb)))^3, at
  // z = 5 x 1.2 is 15 for 60 bins. The errors themselves must match the binomial ones to within
  // their noise (each squared error is uncertain by about sqrt(2/99) = 14%, over 60 bins: ~2%).
  const double k = double(nb), wh = 2 / (9 * k);
  EXPECT_LT(chi2, k + 5 * std::sqrt(2.0 * k) * 1.2);
  EXPECT_GT(chi2, k * std::pow(1 - wh - 5 * 1.2 * std::sqrt(wh), 3));
  EXPECT_NEAR(ratio, 1.0, 0.12);
}

TEST(ContactLocation, ContactDirectorAtTheFoldHasASmallError) {
  // Blocks alternate between contacts at vartheta = 0.1 and pi - 0.1 (near the tips): vartheta_2
  // is pi, the fold of (0, pi], and the jackknife must unwrap the leave-one-out directors.
  ContactLocationHistogram h(LocationBins(1.0, 6, 4), 5);
  for (int s = 0; s < 100; ++s) {
    h.begin_sample(s);
    for (int k = 0; k < 10; ++k) h.add_angle((s / 5) % 2 ? 0.1 : kPi - 0.1, 1.0, 1.0);
  }
  const LocationResult r = h.result();
  ASSERT_EQ(r.blocks, 20u);
  EXPECT_NEAR(std::abs(std::remainder(r.vartheta_m[0], kPi)), 0, 1e-12);
  EXPECT_LT(r.vartheta_m_error[0], 0.05);
  EXPECT_GT(r.vartheta_m_error[0], 0.0);
  EXPECT_LT(r.vartheta_m_error[1], 0.05);
}

TEST(ContactLocation, DiskHistogramIsUndefinedButCounts) {
  ContactLocationHistogram h(LocationBins(0.0, 8, 2), 5);
  h.begin_sample(0);
  for (int k = 0; k < 10; ++k) h.add_angle(0.3 * k, 1.0, 0.5);
  const LocationResult r = h.result();
  EXPECT_EQ(r.weight, 10.0);
  EXPECT_EQ(r.points, 10.0);
  for (const double p : r.P) EXPECT_TRUE(std::isnan(p));
  for (const double x : r.R) EXPECT_TRUE(std::isnan(x));
  for (const double c : r.C) EXPECT_TRUE(std::isnan(c));
  EXPECT_TRUE(std::isnan(r.P_side));
}

TEST(ContactLocation, BlocksFollowTheSampleNumberAndSaveLoadIsExact) {
  const LocationBins bins(0.5, 5, 3);
  ContactLocationHistogram a(bins, 3);
  test::Rng rng(9);
  const auto fill = [&](ContactLocationHistogram& h, int s, test::Rng& g) {
    h.begin_sample(s);
    for (int k = 0; k < 20; ++k) {
      const double l = g.uniform() * bins.half_perimeter();
      h.add_point(l, 1.0, g.uniform());
    }
    const double lo = bins.flat_begin() + 0.1 * g.uniform(),
                 hi = bins.flat_end() - 0.1 * g.uniform();
    h.add_stretch(lo, hi, 1.0, g.uniform());
  };
  for (int s = 0; s < 7; ++s) fill(a, s, rng);
  EXPECT_EQ(a.result().blocks, 2u);  // 0-2, 3-5 complete; 6 open
  EXPECT_THROW(a.begin_sample(6), Error);
  ArrayMap saved;
  a.save(saved, "loc/");
  ContactLocationHistogram b(bins, 3);
  b.load(saved, "loc/");
  test::Rng rng_b = rng;
  for (int s = 7; s < 12; ++s) fill(a, s, rng), fill(b, s, rng_b);
  ArrayMap sa, sb;
  a.save(sa, "");
  b.save(sb, "");
  EXPECT_EQ(sa, sb);
  const LocationResult ra = a.result(), rb = b.result();
  EXPECT_EQ(ra.P, rb.P);
  EXPECT_EQ(ra.P_error, rb.P_error);
  EXPECT_EQ(ra.C, rb.C);
  EXPECT_EQ(ra.blocks, 4u);
  ContactLocationHistogram other(LocationBins(0.5, 5, 4), 3);
  EXPECT_THROW(other.load(saved, "loc/"), Error);
  EXPECT_THROW(ContactLocationHistogram(bins, 1).add_point(0.1, 1, 1), Error);  // no sample
}

TEST(ContactLocation, TwoSampleSumsAddUpToTheContactsAddedOneByOne) {
  // Contacts split between two LocationSamples (as the measurement splits them by rattlers) give
  // the histogram of the same contacts added one by one, and the sample sums of the series.
  const LocationBins bins(2.0, 6, 5);
  ContactLocationHistogram split(bins, 2), single(bins, 2);
  LocationSample a(bins), b(bins);
  test::Rng rng(31);
  const auto u = [&] { return rng.uniform(); };
  for (int s = 0; s < 6; ++s) {
    a.clear();
    b.clear();
    single.begin_sample(s);
    double weight = 0, flat = 0;
    std::complex<double> z2 = 0;
    for (int k = 0; k < 40; ++k) {
      LocationSample& into = u() < 0.3 ? b : a;
      const double w = 0.5 + u(), f = u();
      if (u() < 0.4) {
        const double lo = bins.flat_begin() + 3 * u(), hi = lo + u();
        into.add_stretch(lo, hi, w, f);
        single.add_stretch(lo, hi, w, f);
        flat += w;
        z2 += w * flat_mean_exp(2, lo, std::min(hi, bins.flat_end()), bins.alpha());
      } else {
        const double l = u() * bins.half_perimeter(), v = angle_from_arc(l, bins.alpha());
        into.add_point(l, std::polar(1.0, 2 * v), w, f);
        single.add_point(l, w, f);
        if (l >= bins.flat_begin() && l < bins.flat_end()) flat += w;
        z2 += w * std::polar(1.0, 2 * v);
      }
      weight += w;
    }
    split.add_sample(s, a, &b);
    EXPECT_NEAR(a.weight() + b.weight(), weight, 1e-12);
    EXPECT_NEAR(a.flat_weight() + b.flat_weight(), flat, 1e-12);
    EXPECT_NEAR(std::abs(a.order(0) + b.order(0) - z2), 0, 1e-10);
  }
  const LocationResult x = split.result(), y = single.result();
  ASSERT_EQ(x.P.size(), y.P.size());
  for (std::size_t k = 0; k < x.P.size(); ++k) {
    EXPECT_NEAR(x.P[k], y.P[k], 1e-12) << k;
    EXPECT_NEAR(x.P_error[k], y.P_error[k], 1e-12) << k;
  }
  for (std::size_t q = 0; q < 3; ++q) EXPECT_NEAR(x.C[q], y.C[q], 1e-12) << q;
  EXPECT_NEAR(x.P_side, y.P_side, 1e-12);
  EXPECT_EQ(x.points, 240.0);
  EXPECT_EQ(x.blocks, 3u);
  // A sample binned otherwise is refused.
  EXPECT_THROW(split.add_sample(6, LocationSample(LocationBins(2.0, 6, 4))), Error);
}

TEST(ContactLocation, StatisticalTinyAlphaSystemIsFlatByChiSquared) {
  const double alpha = 1e-6;
  ContactMeasurementOptions o;
  o.cap_bins = 12;
  o.flat_bins = 4;
  o.block_samples = 4;
  ContactMeasurement m(alpha, o), disks(0.0, o);
  // Random configurations of nearly circular particles with isotropic orientations: contacts
  // fall uniformly on the surface.
  test::Rng rng(17);
  for (int s = 0; s < 80; ++s) {
    const Configuration c = test::random_configuration(256, alpha, 0.8, rng);
    NeighborList nl(0.3);
    nl.build(c, 0.0);
    m.observe(c, nl, s);
    Configuration d = c;
    for (std::size_t p = 0; p < d.size(); ++p) d.A[p] = 0;
    disks.observe(d, nl, s);
  }
  const LocationResult r = m.location().result();
  const LocationBins& bins = m.location().bins();
  ASSERT_EQ(r.blocks, 20u);
  EXPECT_GT(r.weight, 40000.0);
  double chi2 = 0;
  int dof = 0;
  for (std::size_t k = 0; k < bins.size(); ++k) {
    if (bins.is_flat(k)) continue;  // expected count W dlambda / H ~ 0.01: no chi^2 term
    chi2 += std::pow((r.P[k] - 1) / r.P_error[k], 2);
    ++dof;
  }
  EXPECT_LT(chi2, dof + 5 * std::sqrt(2.0 * dof) * 1.3);
  // The flat side is 6e-7 of the perimeter: essentially no weight there.
  EXPECT_LT(r.P_side * r.weight, 3.0);
  // Disks: the same contacts, P undefined, counts kept.
  const LocationResult dr = disks.location().result();
  EXPECT_NEAR(dr.points, r.points, 4);
  for (const double p : dr.P) EXPECT_TRUE(std::isnan(p));
  for (const double c : dr.C) EXPECT_TRUE(std::isnan(c));
}

}  // namespace
}  // namespace sphero
