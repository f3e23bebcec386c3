#include "sphero/forces/force_field.hpp"

#include "kernels.hpp"

namespace sphero {

void compute_forces(const Configuration& c, const std::vector<std::int32_t>& first,
                    const std::vector<std::int32_t>& second, KernelKind kernel, Extras extras,
                    ForceResult& out) {
  // The fast kernel writes every entry (its per-particle sums start at +0, so they are never -0
  // and equal 0 + sum bit for bit): clearing first would be a pass over 3 arrays for nothing.
  if (kernel == KernelKind::Reference)
    out.resize(c.size());
  else
    out.size_to(c.size());
  out.energy = out.wxx = out.wxy = out.wyx = out.wyy = 0;
  out.contacts = out.deep_contacts = 0;
  out.min_r_over_d = std::numeric_limits<double>::infinity();
  out.crossed_i = out.crossed_j = -1;
  const bool ex = extras != Extras::No, gaps = extras == Extras::Gaps;
  if (gaps)
    out.min_gap.assign(c.size(), std::numeric_limits<double>::infinity());
  else
    out.min_gap.clear();
  if (kernel == KernelKind::Reference)
    detail::reference_forces(c, first.data(), second.data(), first.size(), ex, gaps, out);
  else
    detail::fast_forces(c, first.data(), second.data(), first.size(), ex, gaps, out);
}

void compute_forces(const Configuration& c, const NeighborList& nl, KernelKind kernel,
                    Extras extras, ForceResult& out) {
  compute_forces(c, nl.first(), nl.second(), kernel, extras, out);
}

}  // namespace sphero
