#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "rng.hpp"
#include "same_bits.hpp"
#include "sphero/core/array_map.hpp"
#include "sphero/core/error.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/geometry/shape.hpp"
#include "sphero/measure/orientation.hpp"

namespace sphero {
namespace {

// Angles from the isolated-particle density P(theta) = sqrt(1 - e^2) / (pi (1 - e cos 2 theta)):
// the phase psi of the tumbling orbit is uniform in time, tan theta = sqrt((1-e)/(1+e)) tan psi.
double jeffery_angle(double e, double psi) {
  return std::atan2(std::sqrt(1 - e) * std::sin(psi), std::sqrt(1 + e) * std::cos(psi));
}
// Its cumulative distribution on [-pi/2, pi/2): psi(theta) / pi + 1/2.
double jeffery_cdf(double e, double theta) {
  return std::atan2(std::sqrt(1 + e) * std::sin(theta), std::sqrt(1 - e) * std::cos(theta)) / kPi +
         0.5;
}

TEST(Orientation, StatisticalJefferyAnglesGiveTheIsolatedOrderAndDensity) {
  const double e = Shape{0.5, 2.0}.anisotropy();  // alpha = 4
  ASSERT_GT(e, 0.5);
  const int bins = 36, samples = 4000, per = 50;
  OrientationHistogram h(bins, 40);
  test::Rng rng(42);
  for (int s = 0; s < samples; ++s) {
    h.begin_sample(s);
    for (int k = 0; k < per; ++k)
      h.add_angle(jeffery_angle(e, rng.uniform(0, kPi)) + kPi * (k % 3));
  }
  const OrientationResult r = h.result();
  ASSERT_EQ(r.blocks, 100u);
  const double n = double(samples) * per;
  EXPECT_EQ(r.count, n);
  // S2 = (1 - sqrt(1 - e^2)) / e along the flow, within 4 standard errors; the errors themselves
  // near the exact standard error sqrt(var(cos 2 theta) / n) (block estimate: ~7% noise).
  const double S2 = isolated_nematic_order(e);
  const double c4 = std::pow(S2, 2);  // <cos 4 theta> of this density is S2^2
  const double se_cos = std::sqrt((0.5 * (1 + c4) - S2 * S2) / n);
  const double se_sin = std::sqrt(0.5 * (1 - c4) / n);
  EXPECT_NEAR(r.S2, S2, 4 * r.S2_error);
  EXPECT_NEAR(r.S2_error / se_cos, 1.0, 0.3);
  EXPECT_NEAR(r.theta2, 0.0, 4 * r.theta2_error);
  EXPECT_NEAR(r.theta2_error / (se_sin / (2 * S2)), 1.0, 0.3);

  // The histogram against the exact mean density of each bin, with its block errors.
  const std::vector<double> edges = h.edges();
  double chi2 = 0, chi2_flat = 0, integral = 0;
  for (int k = 0; k < bins; ++k) {
    const double a = edges[std::size_t(k)], b = edges[std::size_t(k) + 1];
    const double exact = (jeffery_cdf(e, b) - jeffery_cdf(e, a)) / (b - a);
    const double sigma = r.P_error[std::size_t(k)];
    chi2 += std::pow((r.P[std::size_t(k)] - exact) / sigma, 2);
    chi2_flat += std::pow((r.P[std::size_t(k)] - 1 / kPi) / sigma, 2);
    integral += r.P[std::size_t(k)] * (b - a);
  }
  EXPECT_NEAR(integral, 1.0, 1e-12);
  EXPECT_LT(chi2, bins + 5 * std::sqrt(2.0 * bins) * 1.2);
  EXPECT_GT(chi2_flat, 100 * bins);  // a wrong density is seen at once
}

TEST(Orientation, NematicOrderOfHandBuiltSamples) {
  Configuration c;
  c.resize(4);
  for (std::size_t i = 0; i < 4; ++i) c.set_angle(i, kPi / 6 + double(i % 2) * kPi);  // +u and -u
  NematicOrder o = nematic_order(c);
  EXPECT_NEAR(o.S2, 1.0, 1e-15);
  EXPECT_NEAR(o.theta2, kPi / 6, 1e-15);
  c.set_angle(0, 100 * kPi / 180);
  c.set_angle(1, 100 * kPi / 180 + kPi);
  c.set_angle(2, -80 * kPi / 180);
  c.set_angle(3, 100 * kPi / 180 - 4 * kPi);
  o = nematic_order(c);
  EXPECT_NEAR(o.S2, 1.0, 1e-14);
  EXPECT_NEAR(o.theta2, -80 * kPi / 180, 1e-14);  // folded into [-pi/2, pi/2)
  c.set_angle(0, 0);
  c.set_angle(1, 0);
  c.set_angle(2, kPi / 2);
  c.set_angle(3, kPi / 2);
  o = nematic_order(c);
  EXPECT_NEAR(o.S2, 0.0, 1e-15);
}

TEST(Orientation, DirectorAtTheFoldHasASmallError) {
  // Blocks alternate between spines at 90 deg - 0.1 and 90 deg + 0.1: the run's director is at
  // the fold of [-pi/2, pi/2), and leave-one-block-out directors fall on both sides of it. The
  // jackknife must unwrap them (error ~ 0.1 / sqrt(blocks)) rather than see jumps of pi.
  OrientationHistogram h(18, 10);
  for (int s = 0; s < 200; ++s) {
    h.begin_sample(s);
    const double t = 0.5 * kPi + ((s / 10) % 2 ? 0.1 : -0.1);
    for (int k = 0; k < 20; ++k) h.add_angle(t);
  }
  const OrientationResult r = h.result();
  ASSERT_EQ(r.blocks, 20u);
  EXPECT_NEAR(std::abs(r.theta2), 0.5 * kPi, 1e-12);
  EXPECT_LT(r.theta2_error, 0.05);
  EXPECT_GT(r.theta2_error, 0.0);
}

TEST(Orientation, UnitVectorsAndAnglesAgree) {
  OrientationHistogram a(12, 2), b(12, 2);
  test::Rng rng(3);
  for (int s = 0; s < 5; ++s) {
    a.begin_sample(s);
    b.begin_sample(s);
    for (int k = 0; k < 30; ++k) {
      const double t = rng.uniform(-10, 10);
      a.add_angle(t);
      b.add(std::cos(t), std::sin(t));
    }
  }
  // Every bin's centre in every period from -3 pi to 3 pi (two folds, by selects in add and by
  // fold_half in add_angle), far from the edges.
  a.begin_sample(5);
  b.begin_sample(5);
  for (int m = -3; m < 3; ++m)
    for (int k = 0; k < 12; ++k) {
      const double t = -0.5 * kPi + kPi * (k + 0.5) / 12 + m * kPi;
      a.add_angle(t);
      b.add(std::cos(t), std::sin(t));
    }
  const OrientationResult ra = a.result(), rb = b.result();
  EXPECT_EQ(ra.P, rb.P);
  EXPECT_NEAR(ra.S2, rb.S2, 1e-14);
  EXPECT_NEAR(ra.theta2, rb.theta2, 1e-13);
}

TEST(Orientation, ASampleGivesTheBitsOfItsParticlesAddedOneByOne) {
  // add_sample takes the angles in chunks (a loop that vectorises): a size that is not a
  // multiple of the chunk, directions on the axes, diagonals and bin edges included.
  const int bins = 90;
  Configuration c;
  c.resize(64 * 3 + 37);
  test::Rng rng(11);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double t =
        i % 5 == 0 ? -0.5 * kPi + kPi * double(rng.index(bins)) / bins : rng.uniform(-kPi, kPi);
    c.ux[i] = std::cos(t), c.uy[i] = std::sin(t);
    if (i % 7 == 0) c.ux[i] = double(int(rng.index(3)) - 1), c.uy[i] = i % 2 ? 1.0 : -1.0;
    if (i % 11 == 0) c.ux[i] = i % 2 ? -1.0 : 1.0, c.uy[i] = i % 3 ? 0.0 : -0.0;
  }
  // Then an ordered sample: most spines in two neighbouring bins, runs of one bin.
  Configuration ordered = c;
  for (std::size_t i = 0; i < ordered.size(); ++i) {
    const double t = 0.3 + (i % 13 < 9 ? 0.0 : kPi / bins) + 1e-3 * rng.uniform(0, 1);
    ordered.ux[i] = std::cos(t), ordered.uy[i] = std::sin(t);
  }
  OrientationHistogram whole(bins, 2), single(bins, 2);
  for (int s = 0; s < 5; ++s) {
    const Configuration& x = s < 3 ? c : ordered;
    const NematicOrder o = whole.add_sample(s, x);
    // The sample's order as nematic_order has it, to the bit.
    const NematicOrder e = nematic_order(x);
    EXPECT_TRUE(
        test::same_bits(std::vector<double>{o.S2, o.theta2}, std::vector<double>{e.S2, e.theta2}))
        << s;
    single.begin_sample(s);
    for (std::size_t i = 0; i < x.size(); ++i) single.add(x.ux[i], x.uy[i]);
  }
  ArrayMap a, b;
  whole.save(a, "");
  single.save(b, "");
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [key, value] : a) EXPECT_TRUE(test::same_bits(value, b.at(key))) << key;
  EXPECT_EQ(whole.result().count, 5.0 * double(c.size()));
}

TEST(Orientation, SaveLoadIsExactAndRefusesAnotherBinning) {
  OrientationHistogram a(10, 3);
  test::Rng rng(8);
  for (int s = 0; s < 7; ++s) {
    a.begin_sample(s);
    for (int k = 0; k < 10; ++k) a.add_angle(rng.uniform(0, kPi));
  }
  ArrayMap saved;
  a.save(saved, "o/");
  OrientationHistogram b(10, 3);
  b.load(saved, "o/");
  test::Rng rng_b = rng;
  for (int s = 7; s < 13; ++s) {
    a.begin_sample(s);
    b.begin_sample(s);
    for (int k = 0; k < 10; ++k)
      a.add_angle(rng.uniform(0, kPi)), b.add_angle(rng_b.uniform(0, kPi));
  }
  ArrayMap sa, sb;
  a.save(sa, "");
  b.save(sb, "");
  EXPECT_EQ(sa, sb);
  EXPECT_EQ(a.result().P_error, b.result().P_error);
  EXPECT_EQ(a.result().blocks, 4u);
  OrientationHistogram other(11, 3);
  EXPECT_THROW(other.load(saved, "o/"), Error);
  EXPECT_THROW(b.begin_sample(12), Error);
  EXPECT_THROW(OrientationHistogram(0, 3), Error);
}

}  // namespace
}  // namespace sphero
