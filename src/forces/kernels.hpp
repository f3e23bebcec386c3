#pragma once
// Internal: the two force kernels behind compute_forces().
#include <cstdint>

#include "sphero/forces/force_field.hpp"

namespace sphero::detail {

// Where a kernel writes the near pairs (NearList): room for every pair; count of those written.
struct NearOut {
  double reach = 0;
  std::int32_t* first = nullptr;
  std::int32_t* second = nullptr;
  std::size_t count = 0;
};

// Both add into out.fx/fy/tau (zeroed by the caller) and, with extras, into the sums; with gaps
// (which implies extras) into out.min_gap (set to inf by the caller); with near, the pairs with
// spine distance below d + near->reach or crossed into *near, in pair order.
void reference_forces(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                      std::size_t npairs, bool extras, bool gaps, ForceResult& out, NearOut* near);
// The fast kernel with `done` (pairs ordered as ForcesDone requires) calls it as it goes and
// packs its records just ahead of the pairs.
void fast_forces(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                 std::size_t npairs, bool extras, bool gaps, ForceResult& out, NearOut* near,
                 const ForcesDone* done);

}  // namespace sphero::detail
