#pragma once
// Internal: the two force kernels behind compute_forces().
#include <cstdint>

#include "sphero/forces/force_field.hpp"

namespace sphero::detail {

// Both add into out.fx/fy/tau (zeroed by the caller) and, with extras, into the sums; with gaps
// (which implies extras) into out.min_gap (set to inf by the caller).
void reference_forces(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                      std::size_t npairs, bool extras, bool gaps, ForceResult& out);
void fast_forces(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                 std::size_t npairs, bool extras, bool gaps, ForceResult& out);

}  // namespace sphero::detail
