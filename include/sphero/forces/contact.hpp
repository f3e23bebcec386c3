#pragma once
// The full contact of two spherocylinders: the pair law (pair_law.hpp) with the contact type,
// the side-to-side stretches and the midpoint rule. A pure function, no loops over particles.
//
//   contact  c = P_i - (R_i/d)(P_i - P_j); arms s_ij = c - r_i, s_ji = c - r_j
//   torques  tau_i = (s_ij x F_ij)_z, tau_j = (s_ji x F_ji)_z (evaluated as in pair_law.hpp)
// Force points: the closest points of the spines, except for side-to-side contacts of spines
// parallel to numerical accuracy (|sin(theta_i - theta_j)| < 1e-8), where the force acts at the
// middle of the overlap on each spine (the closest points are then not unique).
#include <cstdint>

#include "sphero/forces/pair_law.hpp"
#include "sphero/geometry/spine_geometry.hpp"

namespace sphero {

enum class ContactType : std::uint8_t { TipToTip = 0, TipToSide = 1, SideToSide = 2 };
inline const char* to_string(ContactType t) {
  switch (t) {
    case ContactType::TipToTip:
      return "tip-to-tip";
    case ContactType::TipToSide:
      return "tip-to-side";
    case ContactType::SideToSide:
      return "side-to-side";
  }
  return "?";
}

struct Contact {
  double r = 0, d = 0;    // spine distance and R_i + R_j
  double nx = 0, ny = 0;  // unit normal from j towards i
  double s = 0, t = 0;    // force points P_i = r_i + s u_i, P_j = r_j + t u_j
  double fx = 0, fy = 0;  // force on i
  double torque_i = 0, torque_j = 0;
  double energy = 0;
  double arm_ix = 0, arm_iy = 0;  // s_ij = c - r_i
  double arm_jx = 0, arm_jy = 0;  // s_ji = c - r_j (image of j)
  ContactType type = ContactType::TipToTip;
  Stretch on_i, on_j;  // side-to-side: the overlapping stretches of the flat sides
  bool parallel_midpoint = false;
  // Closest point strictly inside the spine (not at an end): the surface point is on a flat side.
  bool on_flat_i = false, on_flat_j = false;
};

enum class ContactStatus { Apart, Touching, Crossed };

// Evaluates the pair; fills `out` when the particles touch. For alpha = 0 (A_i = A_j = 0) the
// contact type is meaningless (reported as tip-to-tip) and callers treat it as undefined.
ContactStatus evaluate_contact(const SpinePair& p, double Ri, double Rj, Contact& out);
// The same from a pair law already evaluated on the pair (its approach and contact): the same
// result as from its inputs, without evaluating them again.
ContactStatus evaluate_contact(const PairLaw& law, Contact& out);

}  // namespace sphero
