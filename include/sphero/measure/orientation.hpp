#pragma once
// Orientation of the spines (SPEC section 2; the companion paper's observables):
//   S2 = |<exp(2 i theta)>|,  theta2 = arg<exp(2 i theta)> / 2 in [-pi/2, pi/2)  (0 = flow
//   direction)
// with <.> over all particles of all samples (the magnitude of the run average, not the average of
// per-sample magnitudes), and the density P(theta) of theta mod pi on [-pi/2, pi/2) (the isolated
// particle's density peaks at theta = 0, the middle), normalised so that sum_k P_k dtheta = 1.
// theta is taken from the unit spine vector u: exp(2 i theta) = (ux^2 - uy^2) + i (2 ux uy).
//
// Errors: as for ContactLocationHistogram, one row of counts and sums per block of block_samples
// samples (by sample number), block jackknife over the complete rows.
#include <cstddef>
#include <string>
#include <vector>

#include "sphero/core/array_map.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/measure/block_rows.hpp"

namespace sphero {

// Nematic order of one sample: S2 in [0, 1], theta2 in [-pi/2, pi/2) (NaN for S2 = 0 exactly or
// an empty configuration).
struct NematicOrder {
  double S2 = 0, theta2 = 0;
};
NematicOrder nematic_order(const Configuration& c);

struct OrientationResult {
  std::vector<double> P, P_error;  // per bin, units 1/radian
  double S2 = 0, S2_error = 0;
  double theta2 = 0, theta2_error = 0;
  double count = 0;        // orientations accumulated
  std::size_t blocks = 0;  // complete blocks behind the errors
};

class OrientationHistogram {
 public:
  OrientationHistogram(int bins, std::size_t block_samples);  // Error unless both >= 1

  // Starts sample number `sample` (0-based; must increase).
  void begin_sample(long long sample);
  // One spine direction (unit vector), or one angle (radians, any branch).
  void add(double ux, double uy);
  void add_angle(double theta);
  // begin_sample and every particle of c; returns the sample's nematic order, with the bits of
  // nematic_order(c) (from the same per-particle values: one pass instead of two).
  NematicOrder add_sample(long long sample, const Configuration& c);

  int bins() const { return nb_; }
  // Bin edges on [-pi/2, pi/2) (bins() + 1 values).
  std::vector<double> edges() const;
  std::size_t block_samples() const { return blocks_.block_samples; }
  OrientationResult result() const;

  void save(ArrayMap& out, const std::string& prefix) const;
  void load(const ArrayMap& in, const std::string& prefix);  // refuses another binning

 private:
  // Row layout: counts[nb], sum cos 2theta, sum sin 2theta, count, samples.
  void add_parts(double c2, double s2, double bin);  // one direction into the open row
  std::vector<double> evaluate(const std::vector<double>& s, const std::vector<double>& ref) const;

  int nb_;
  BlockRows blocks_;  // per-block sums (errors)
};

}  // namespace sphero
