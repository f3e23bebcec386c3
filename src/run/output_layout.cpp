#include "sphero/run/output_layout.hpp"

#include "sphero/measure/contact_measurement.hpp"
#include "sphero/measure/sampler.hpp"
#include "sphero/run/summary.hpp"
#include "sphero/run/task_run.hpp"

namespace sphero {

OutputLayout output_layout(const TaskParams& p) {
  OutputLayout out;
  out.series = Sampler::columns();
  SampleSeries s(out.series);
  const std::vector<double> row(out.series.size(), 1.0);
  s.append(row);
  s.append(row);
  for (const auto& kv : summarize(s, p.gdot)) out.averages.push_back(kv.first);
  ArrayMap m;
  ContactMeasurement(p.alpha, contact_options(p)).results(m);
  for (const auto& [k, v] : m) out.measurements.emplace_back(k, v.size());
  return out;
}

}  // namespace sphero
