#pragma once
// All contact and orientation statistics of a run, updated once per sample (SPEC section 2):
// contact list and rattlers (contact_analysis.hpp), P(vartheta), R(vartheta), P_side, C_m with all
// contacts and without rattlers (contact_location.hpp), P(theta), S2, theta2 (orientation.hpp).
//
// Weights. In P(vartheta) every contact counts once on each of its two particles (weight 1 each;
// a side-to-side contact spread over its stretch); "without rattlers" keeps the contacts whose two
// particles are both non-rattlers. Z counts a side-to-side contact twice (ContactSample::z).
//
// Errors. Histograms keep one row per block of `block_samples` consecutive samples (by sample
// number); per-bin errors are block jackknife errors over complete blocks (see
// ContactLocationHistogram). Scalars (Z, fractions, S2 of each sample, the per-sample sums behind
// C_m) go to the time series, whose errors the analysis takes by blocking.
//
// Exact continuation: save() writes the full accumulated state, load() restores it; a run that is
// saved, loaded and continued gives bit-identical results to one that was not.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "sphero/core/array_map.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/geometry/neighbor_list.hpp"
#include "sphero/measure/contact_analysis.hpp"
#include "sphero/measure/contact_location.hpp"
#include "sphero/measure/orientation.hpp"

namespace sphero {

struct ContactMeasurementOptions {
  int side_weight = 2;              // weight of a side-to-side contact in the rattler count (1, 2)
  int cap_bins = 45;                // P(vartheta) bins on each cap, uniform in arc length
  int flat_bins = 30;               // P(vartheta) bins on the flat side, uniform in arc length
  int theta_bins = 90;              // P(theta) bins on [-pi/2, pi/2)
  std::size_t block_samples = 100;  // samples per block row of the histograms
  void validate() const;            // Error naming the field and its allowed range
};

class ContactMeasurement {
 public:
  // alpha: the asphericity A/R shared by all particles (fixes the P(vartheta) bins).
  explicit ContactMeasurement(double alpha, const ContactMeasurementOptions& options = {});

  // One sample: c with its neighbour list (holding every touching pair), `sample` its 0-based
  // number (must increase). Error if a particle's A/R differs from alpha, or spines cross.
  void observe(const Configuration& c, const NeighborList& nl, long long sample);
  // The same from explicit candidate pairs (tests, tiny systems).
  void observe(const Configuration& c, const std::vector<std::int32_t>& first,
               const std::vector<std::int32_t>& second, long long sample);

  // Per-sample scalars, for the time series (series_values() in this order, for the last sample):
  //   contacts          touching pairs
  //   z                 2 (n_tt + n_ts + 2 n_ss) / N
  //   z_no_rattlers     the same among non-rattlers (NaN if all are rattlers)
  //   rattler_fraction  N_r / N;  rattler_rounds: rounds of the removal
  //   frac_side_side, frac_tip_side, frac_tip_tip: type fractions, side-to-side double (NaN at
  //                     alpha = 0 or without contacts)
  //   wide_side_side    side-to-side contacts with d - r > 2 min(A) (diagnostic, SPEC section 1)
  //   p_side            weight on flat sides / total weight, this sample (NaN at alpha = 0)
  //   loc_weight        total location weight W of the sample (2 per contact)
  //   loc_cos{2,4,6}, loc_sin{2,4,6}: sum of w cos(m vartheta), w sin(m vartheta) over the sample,
  //                     so that C_m = |<sum>| / <W> over any set of samples (NaN at alpha = 0)
  //   s2, theta2        nematic order and director of the sample
  static const std::vector<std::string>& series_names();
  const std::vector<double>& series_values() const { return values_; }

  const ContactSample& last_sample() const { return sample_; }
  const ContactLocationHistogram& location() const { return loc_all_; }
  const ContactLocationHistogram& location_without_rattlers() const { return loc_kept_; }
  const OrientationHistogram& orientation() const { return orient_; }
  double alpha() const { return alpha_; }
  const ContactMeasurementOptions& options() const { return options_; }

  // Run totals, summed over samples.
  struct Totals {
    double samples = 0, particles = 0, rattlers = 0;
    double weighted_contacts = 0, weighted_contacts_kept = 0;  // sums of z weights
    std::array<double, 3> by_type{};                           // by ContactType
    double wide_side_to_side = 0;
  };
  const Totals& totals() const { return totals_; }

  // Full state under "contacts/..." keys; load refuses other options or another alpha.
  void save(ArrayMap& out) const;
  void load(const ArrayMap& in);
  // Final estimates under "contacts/..." keys, for result files: bin edges, P, R (with errors,
  // all contacts "_all" and without rattlers "_nr"), P_side, C_m, vartheta_m, P(theta), S2,
  // theta2, and the run-average Z, Z without rattlers, rattler and type fractions from the totals.
  void results(ArrayMap& out) const;

 private:
  void update(const Configuration& c, long long sample);

  double alpha_;
  ContactMeasurementOptions options_;
  ContactLocationHistogram loc_all_, loc_kept_;
  OrientationHistogram orient_;
  LocationSample kept_, rattled_;  // this sample's contacts among non-rattlers, and the others
  // Scratch of update, kept and others: the ends of side-to-side contacts (stretches; arrays that
  // only grow) and of the others (points; a batch), the first n of each.
  struct Stretches {
    std::vector<double> lo, hi, f;
    std::size_t n = 0;
  };
  struct Points {
    std::vector<double> arc, sa, sb, f;
    std::size_t n = 0;
  };
  std::array<Stretches, 2> stretches_;
  std::array<Points, 2> points_;
  ContactSample sample_;
  Totals totals_;
  std::vector<double> values_;
};

}  // namespace sphero
