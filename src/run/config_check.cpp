#include "sphero/run/config_check.hpp"

#include <cmath>
#include <sstream>

#include "sphero/core/error.hpp"

namespace sphero {
namespace {
bool close_rel(double a, double b, double rel) {
  return std::abs(a - b) <= rel * std::abs(b);
}
}  // namespace

void check_configuration_matches(const Configuration& c, const TaskParams& p,
                                 const std::string& source) {
  const std::string at = "configuration '" + source + "': ";
  std::ostringstream m;
  if ((long long)c.size() != p.N) {
    m << at << "has " << c.size() << " particles, but -N is " << p.N;
    throw Error(m.str());
  }
  constexpr double rel = 1e-9;
  const double r_small = 0.5, r_big = 0.5 * p.size_ratio;
  std::size_t small = 0;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const bool is_small = close_rel(c.R[i], r_small, rel);
    if (!is_small && !close_rel(c.R[i], r_big, rel)) {
      m << at << "particle " << i << " has R = " << to_text(c.R[i]) << ", neither 0.5 (small) nor "
        << to_text(r_big) << " (big: 0.5 * -size_ratio " << to_text(p.size_ratio) << ")";
      throw Error(m.str());
    }
    small += is_small ? 1 : 0;
    if (!close_rel(c.A[i], p.alpha * c.R[i], rel)) {
      m << at << "particle " << i << " has A/R = " << to_text(c.A[i] / c.R[i]) << ", but -alpha is "
        << to_text(p.alpha);
      throw Error(m.str());
    }
  }
  // With -size_ratio 1 every particle is "small"; otherwise half must be each.
  if (r_big != r_small && small != c.size() / 2) {
    m << at << "has " << small << " small (R = 0.5) and " << c.size() - small
      << " big (R = " << to_text(r_big) << ") particles; -N " << p.N << " with -size_ratio "
      << to_text(p.size_ratio) << " needs " << p.N / 2 << " of each";
    throw Error(m.str());
  }
  const double phi = c.packing_fraction();
  if (!close_rel(phi, p.phi, rel)) {
    m << at << "packing fraction " << to_text(phi) << " (L = " << to_text(c.box.L)
      << ") differs from -phi " << to_text(p.phi) << " by more than " << to_text(rel)
      << " relative";
    throw Error(m.str());
  }
}

}  // namespace sphero
