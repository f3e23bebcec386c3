// Plain scalar kernel: the contact law pair by pair. Slow, obviously right.
#include "kernels.hpp"
#include "sphero/forces/contact.hpp"

namespace sphero::detail {

void reference_forces(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                      std::size_t npairs, bool extras, ForceResult& out) {
  for (std::size_t k = 0; k < npairs; ++k) {
    const std::size_t i = first[k], j = second[k];
    double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
    c.box.nearest_image(dx, dy);
    Contact ct;
    const ContactStatus st = evaluate_contact(
        {dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}, c.R[i], c.R[j], ct);
    if (st == ContactStatus::Crossed) {
      if (out.crossed_i < 0) out.crossed_i = int(i), out.crossed_j = int(j);
      continue;
    }
    if (st == ContactStatus::Apart) continue;
    out.fx[i] += ct.fx;
    out.fy[i] += ct.fy;
    out.fx[j] -= ct.fx;
    out.fy[j] -= ct.fy;
    out.tau[i] += ct.torque_i;
    out.tau[j] += ct.torque_j;
    if (extras) {
      out.energy += ct.energy;
      out.wxx += dx * ct.fx;
      out.wxy += dx * ct.fy;
      out.wyx += dy * ct.fx;
      out.wyy += dy * ct.fy;
      ++out.contacts;
      if (ct.r < 0.05 * ct.d) ++out.deep_contacts;
      if (ct.r / ct.d < out.min_r_over_d) out.min_r_over_d = ct.r / ct.d;
      if (ct.r < out.min_gap[i]) out.min_gap[i] = ct.r;
      if (ct.r < out.min_gap[j]) out.min_gap[j] = ct.r;
    }
  }
}

}  // namespace sphero::detail
