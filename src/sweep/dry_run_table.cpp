#include "sphero/sweep/dry_run_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "sphero/core/error.hpp"
#include "sphero/sweep/task_cost.hpp"

namespace sphero {
namespace {

std::string printf_text(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string hours_text(double h) {
  // Tiny test tasks keep a significant digit; long ones need no fraction.
  if (h > 0 && h < 0.001) return printf_text("%.1e", h);
  return printf_text(h < 10 ? "%.3f" : h < 1000 ? "%.1f" : "%.0f", h);
}

// Hours, with days added when it is long enough for days to be the useful unit.
std::string duration_text(double seconds) {
  const double h = seconds / 3600;
  std::string s = hours_text(h) + " h";
  if (h >= 48) s += " (" + printf_text("%.1f", h / 24) + " days)";
  return s;
}

}  // namespace

std::string format_dry_run(const std::vector<PlannedTask>& tasks, const DryRunEstimate& e) {
  const double ns = e.ns_per_particle_step;
  std::vector<std::vector<std::string>> rows;
  rows.push_back(
      {"#", "key", "alpha", "phi", "gdot", "seed", "strain", "steps", "particle-steps", "hours"});
  double total_ps = 0, total_s = 0, longest_s = -1;
  std::string longest_key;
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    const TaskParams& p = tasks[k].params;
    const double ps = particle_steps(p), s = estimated_seconds(p, ns);
    total_ps += ps;
    total_s += s;
    if (s > longest_s) {
      longest_s = s;
      longest_key = tasks[k].key;
    }
    rows.push_back({std::to_string(k + 1), tasks[k].key, to_text(p.alpha), to_text(p.phi),
                    to_text(p.gdot), std::to_string(p.seed), to_text(p.strain),
                    std::to_string(p.total_steps()), printf_text("%.3e", ps),
                    hours_text(s / 3600)});
  }
  std::vector<std::size_t> width(rows[0].size(), 0);
  for (const auto& r : rows)
    for (std::size_t c = 0; c < r.size(); ++c) width[c] = std::max(width[c], r[c].size());

  std::ostringstream out;
  out << "sweep: " << tasks.size() << " task" << (tasks.size() == 1 ? "" : "s") << "; cost at "
      << printf_text("%.1f", ns) << " ns per particle-step"
      << (e.speed_source.empty() ? "" : " (" + e.speed_source + ")") << "\n\n";
  for (const auto& r : rows) {
    std::string line;
    for (std::size_t c = 0; c < r.size(); ++c) {
      const std::string pad(width[c] - r[c].size(), ' ');
      // The key reads best left-aligned, numbers right-aligned.
      line += (c ? "  " : "") + (c == 1 ? r[c] + pad : pad + r[c]);
    }
    out << line.substr(0, line.find_last_not_of(' ') + 1) << "\n";
  }
  out << "\ntotals: " << tasks.size() << " task" << (tasks.size() == 1 ? "" : "s") << ", "
      << printf_text("%.3e", total_ps) << " particle-steps, " << hours_text(total_s / 3600)
      << " core-hours";
  if (!tasks.empty())
    out << "; longest task " << duration_text(longest_s) << " (" << longest_key << ")";
  out << "\n";
  out << "expected wall time: ";
  if (std::isfinite(e.expected_wall_seconds) && e.expected_wall_seconds >= 0)
    out << duration_text(e.expected_wall_seconds) << " on " << e.workers << " worker"
        << (e.workers == 1 ? "" : "s") << "\n";
  else
    out << "not known\n";
  return out.str();
}

}  // namespace sphero
