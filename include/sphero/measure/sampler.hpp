#pragma once
// Per-sample measurements taken at the configuration a step starts from, with the forces and
// rates of that step (SPEC section 2). Measurements only read the state: the trajectory is the
// same with and without them.
#include <string>
#include <vector>

#include "sphero/core/array_map.hpp"
#include "sphero/dynamics/heun_integrator.hpp"
#include "sphero/measure/contact_measurement.hpp"

namespace sphero {

// Scalar time series, one column per quantity, one row per sample.
class SampleSeries {
 public:
  SampleSeries() = default;
  explicit SampleSeries(std::vector<std::string> names);
  const std::vector<std::string>& names() const { return names_; }
  std::size_t rows() const { return cols_.empty() ? 0 : cols_[0].size(); }
  void append(const std::vector<double>& row);
  // Throws sphero::Error for an unknown name.
  const std::vector<double>& column(const std::string& name) const;
  std::size_t index(const std::string& name) const;
  void save(ArrayMap& out, const std::string& prefix) const;
  void load(const ArrayMap& in, const std::string& prefix);  // columns missing -> Error

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<double>> cols_;
};

class Sampler : public StepObserver {
 public:
  // Columns of the base series:
  //   strain; pxx_el pxy_el pyx_el pyy_el; pxx_dis pxy_dis pyx_dis pyy_dis (stress tensor parts);
  //   energy (elastic energy per particle); z_pairs (2 x touching pairs / N);
  //   spin (<dtheta/dt>/gdot over particles); cos2, sin2 (<cos 2theta>, <sin 2theta>);
  //   deep_contacts (pairs with r < 0.05 d); min_r_over_d (smallest r/d of touching pairs).
  // followed by ContactMeasurement::series_names() (Z, rattlers, contact types, S2, ...).
  static std::vector<std::string> base_columns();
  static std::vector<std::string> columns();

  Sampler(const Mobility& m, double gdot, double alpha, const ContactMeasurementOptions& opts);
  // The contacts come from the near list where given (fewer pairs, the same contacts in the same
  // order), else from the neighbour list.
  void observe(const Configuration& c, const NeighborList& nl, const NearList* near,
               const ForceResult& f, const Rates& r, double strain, long long step) override;

  const SampleSeries& series() const { return series_; }
  const ContactMeasurement& contacts() const { return contacts_; }
  void save(ArrayMap& out) const;
  void load(const ArrayMap& in);
  // Final estimates of the histogram-type measurements (P(vartheta), C_m, P(theta), ...).
  void results(ArrayMap& out) const { contacts_.results(out); }

 private:
  const Mobility* mob_;
  double gdot_;
  SampleSeries series_;
  ContactMeasurement contacts_;
  std::vector<double> row_;
};

}  // namespace sphero
