#include "sphero/forces/contact.hpp"

#include <cmath>

namespace sphero {

ContactStatus evaluate_contact(const SpinePair& p, double Ri, double Rj, Contact& out) {
  PairLaw law(p, Ri, Rj);
  law.evaluate();
  return evaluate_contact(law, out);
}

ContactStatus evaluate_contact(const PairLaw& evaluated, Contact& out) {
  if (evaluated.crossed) return ContactStatus::Crossed;
  if (!evaluated.touching) return ContactStatus::Apart;
  PairLaw law = evaluated;
  law.classify();
  if (law.midpoint) {
    law.apply_midpoint();
    if (law.crossed) return ContactStatus::Crossed;
  }
  const SpinePair& p = law.p;
  Contact c;
  c.type = law.side_to_side ? ContactType::SideToSide
                            : (law.tip_to_tip ? ContactType::TipToTip : ContactType::TipToSide);
  c.on_i = {law.lo_i, law.hi_i, law.end_lo_i, law.end_hi_i};
  c.on_j = {law.lo_j, law.hi_j, law.end_lo_j, law.end_hi_j};
  c.parallel_midpoint = law.midpoint;
  c.d = law.d;
  c.r = law.r;
  c.s = law.s;
  c.t = law.t;
  c.on_flat_i = std::abs(c.s) < p.Ai;
  c.on_flat_j = std::abs(c.t) < p.Aj;
  c.nx = law.nx;
  c.ny = law.ny;
  c.fx = law.fx;
  c.fy = law.fy;
  c.energy = law.energy;
  c.torque_i = law.torque_i;
  c.torque_j = law.torque_j;
  // Contact point relative to r_i and to r_j.
  const double back = law.Ri / law.d * c.r;
  c.arm_ix = c.s * p.uix - back * c.nx;
  c.arm_iy = c.s * p.uiy - back * c.ny;
  c.arm_jx = p.dx + c.arm_ix;
  c.arm_jy = p.dy + c.arm_iy;
  out = c;
  return ContactStatus::Touching;
}

}  // namespace sphero
