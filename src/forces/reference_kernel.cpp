// Plain scalar kernel: the pair law pair by pair, the full contact (the midpoint rule) where it
// flags near-parallel rods. Slow, obviously right.
#include "kernels.hpp"
#include "sphero/forces/contact.hpp"

namespace sphero::detail {

void reference_forces(const Configuration& c, const std::int32_t* first, const std::int32_t* second,
                      std::size_t npairs, bool extras, bool gaps, ForceResult& out, NearOut* near) {
  const ImageFrame frame(c.box);
  for (std::size_t k = 0; k < npairs; ++k) {
    const std::size_t i = first[k], j = second[k];
    double dx = c.x[i] - c.x[j], dy = c.y[i] - c.y[j];
    frame.nearest_image(dx, dy);
    PairLaw law({dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]}, c.R[i], c.R[j]);
    law.evaluate();
    if (near && (law.crossed || law.r < law.d + near->reach)) {
      near->first[near->count] = first[k], near->second[near->count] = second[k];
      ++near->count;
    }
    Contact ct;
    ContactStatus st = ContactStatus::Apart;
    if (law.near_parallel) {
      st = evaluate_contact(law, ct);
    } else if (law.crossed) {
      st = ContactStatus::Crossed;
    } else if (law.touching) {
      st = ContactStatus::Touching;
      ct.fx = law.fx, ct.fy = law.fy, ct.torque_i = law.torque_i, ct.torque_j = law.torque_j;
      ct.energy = law.energy, ct.r = law.r, ct.d = law.d;
    }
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
      const double rod = ct.r / ct.d;
      if (rod < 0.05) ++out.deep_contacts;
      if (rod < out.min_r_over_d) out.min_r_over_d = rod;
      if (gaps && ct.r < out.min_gap[i]) out.min_gap[i] = ct.r;
      if (gaps && ct.r < out.min_gap[j]) out.min_gap[j] = ct.r;
    }
  }
}

}  // namespace sphero::detail
