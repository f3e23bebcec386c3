#pragma once
// Internal: the two force kernels behind compute_forces().
#include <cstdint>

#include "sphero/forces/force_field.hpp"

namespace sphero::detail {

// Both add into out.fx/fy/tau (zeroed by the caller) and, with extras, into the sums.
void reference_forces(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                      std::size_t npairs, bool extras, ForceResult& out);
void fast_forces(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                 std::size_t npairs, bool extras, ForceResult& out);

}  // namespace sphero::detail
