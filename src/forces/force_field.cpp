#include "sphero/forces/force_field.hpp"

#include <algorithm>

#include "kernels.hpp"
#include "sphero/core/error.hpp"
#include "sphero/forces/pair_lanes.hpp"

namespace sphero {

namespace {

void forces_over(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                 std::size_t npairs, KernelKind kernel, Extras extras, ForceResult& out,
                 NearList* take, bool ordered, const ForcesDone* done) {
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
  // The near list is written in place (at most every pair is near, and a kernel may store a
  // block's worth past the last): sized to the pairs and a block first, cut to what was taken
  // after.
  detail::NearOut near;
  // (Empty lists may share a null data pointer: no pair is read then.)
  if (take && npairs > 0 && (take->first.data() == first || take->second.data() == second))
    throw Error(
        "compute_forces: the near list to take is the pair list being evaluated (it is "
        "rewritten while read)");
  if (take) {
    take->first.resize(npairs + kPairLanes), take->second.resize(npairs + kPairLanes);
    near = {take->reach, take->first.data(), take->second.data(), 0};
  }
  const bool as_it_goes = done && ordered && kernel == KernelKind::Fast && c.size() > done->above();
  if (kernel == KernelKind::Reference)
    detail::reference_forces(c, first, second, npairs, ex, gaps, out, take ? &near : nullptr);
  else
    detail::fast_forces(c, first, second, npairs, ex, gaps, out, take ? &near : nullptr,
                        as_it_goes ? done : nullptr);
  if (take) {
    take->first.resize(near.count), take->second.resize(near.count);
    take->ordered = ordered;
  }
  if (done && !as_it_goes) (*done)(0, c.size());
}

}  // namespace

PairWindow pair_window(const std::vector<std::int32_t>& first,
                       const std::vector<std::int32_t>& second, std::size_t n) {
  const std::size_t np = std::min(first.size(), second.size());
  // Partners more than half the particles apart: across the box's edge in y.
  std::size_t far = n;
  for (std::size_t p = 0; p < np; ++p) {
    const std::size_t i = std::size_t(first[p]), j = std::size_t(second[p]);
    if (j > i + n / 2 && j < far) far = j;
  }
  if (far < n) far = far / PairWindow::kAlign * PairWindow::kAlign;
  PairWindow w;
  std::size_t span = 0;
  for (std::size_t b = 0; b < np; b += kPairLanes) {
    const std::size_t lo = std::size_t(first[b]), e = std::min(np, b + kPairLanes);
    for (std::size_t p = b; p < e; ++p)
      for (const std::int32_t q : {first[p], second[p]}) {
        const std::size_t i = std::size_t(q);
        if (q < 0 || i >= n || (i < far && i < lo)) return w;  // not ordered
        if (i < far) span = std::max(span, i - lo);
      }
  }
  w.far_from = far, w.span = span;
  return w;
}

void compute_forces(const Configuration& c, const std::vector<std::int32_t>& first,
                    const std::vector<std::int32_t>& second, KernelKind kernel, Extras extras,
                    ForceResult& out, NearList* take) {
  forces_over(c, first.data(), second.data(), first.size(), kernel, extras, out, take, false,
              nullptr);
}

void compute_forces(const Configuration& c, const NeighborList& nl, KernelKind kernel,
                    Extras extras, ForceResult& out, NearList* take, const ForcesDone* done) {
  forces_over(c, nl.first().data(), nl.second().data(), nl.size(), kernel, extras, out, take, true,
              done);
}

void compute_forces(const Configuration& c, const NearList& near, KernelKind kernel, Extras extras,
                    ForceResult& out, const ForcesDone* done) {
  forces_over(c, near.first.data(), near.second.data(), near.size(), kernel, extras, out, nullptr,
              near.ordered, done);
}

}  // namespace sphero
