#include "sphero/measure/sampler.hpp"

#include <algorithm>
#include <limits>

#include "sphero/core/error.hpp"
#include "sphero/measure/stress.hpp"

namespace sphero {

SampleSeries::SampleSeries(std::vector<std::string> names)
    : names_(std::move(names)), cols_(names_.size()) {}

void SampleSeries::append(const std::vector<double>& row) {
  if (row.size() != cols_.size()) throw Error("sample series: row of wrong length");
  for (std::size_t k = 0; k < row.size(); ++k) cols_[k].push_back(row[k]);
}

std::size_t SampleSeries::index(const std::string& name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it == names_.end()) throw Error("sample series: no column '" + name + "'");
  return std::size_t(it - names_.begin());
}

const std::vector<double>& SampleSeries::column(const std::string& name) const {
  return cols_[index(name)];
}

void SampleSeries::save(ArrayMap& out, const std::string& prefix) const {
  for (std::size_t k = 0; k < names_.size(); ++k) out[prefix + names_[k]] = cols_[k];
}

void SampleSeries::load(const ArrayMap& in, const std::string& prefix) {
  for (std::size_t k = 0; k < names_.size(); ++k) {
    const auto it = in.find(prefix + names_[k]);
    if (it == in.end()) throw Error("sample series: saved state lacks column '" + names_[k] + "'");
    cols_[k] = it->second;
  }
  for (const auto& c : cols_)
    if (c.size() != cols_[0].size()) throw Error("sample series: saved columns differ in length");
}

std::vector<std::string> Sampler::base_columns() {
  return {"strain",  "pxx_el",  "pxy_el",        "pyx_el",      "pyy_el",  "pxx_dis",
          "pxy_dis", "pyx_dis", "pyy_dis",       "energy",      "z_pairs", "spin",
          "cos2",    "sin2",    "deep_contacts", "min_r_over_d"};
}

std::vector<std::string> Sampler::columns() {
  std::vector<std::string> c = base_columns();
  for (const auto& n : ContactMeasurement::series_names()) c.push_back(n);
  return c;
}

Sampler::Sampler(const Mobility& m, double gdot, double alpha,
                 const ContactMeasurementOptions& opts)
    : mob_(&m), gdot_(gdot), series_(columns()), contacts_(alpha, opts) {}

void Sampler::observe(const Configuration& c, const NeighborList& nl, const NearList* near,
                      const ForceResult& f, const Rates& r, double strain, long long /*step*/) {
  const StressSample s = sample_stress(c, f, r, *mob_, gdot_);
  const double n = double(c.size());
  double spin = 0, c2 = 0, s2 = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    spin += r.w[i];
    c2 += c.ux[i] * c.ux[i] - c.uy[i] * c.uy[i];
    s2 += 2.0 * c.ux[i] * c.uy[i];
  }
  row_ = {strain,
          s.el.xx,
          s.el.xy,
          s.el.yx,
          s.el.yy,
          s.dis.xx,
          s.dis.xy,
          s.dis.yx,
          s.dis.yy,
          f.energy / n,
          2.0 * double(f.contacts) / n,
          spin / n / gdot_,
          c2 / n,
          s2 / n,
          double(f.deep_contacts),
          f.contacts > 0 ? f.min_r_over_d : std::numeric_limits<double>::quiet_NaN()};
  if (near)
    contacts_.observe(c, near->first, near->second, (long long)series_.rows());
  else
    contacts_.observe(c, nl, (long long)series_.rows());
  const auto& extra = contacts_.series_values();
  row_.insert(row_.end(), extra.begin(), extra.end());
  series_.append(row_);
}

void Sampler::save(ArrayMap& out) const {
  series_.save(out, "series/");
  contacts_.save(out);
}
void Sampler::load(const ArrayMap& in) {
  series_.load(in, "series/");
  contacts_.load(in);
}

}  // namespace sphero
