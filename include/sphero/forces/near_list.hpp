#pragma once
// The pairs of the neighbour list that are near contact: those whose spine distance was below
// d + reach (or whose spines crossed) when a force evaluation over the whole list took them, in
// the list's order. A pair that does not touch adds nothing to a force, torque or sum (its zeros
// leave sums that are never -0 as they are), so forces over this list have the bits of forces over
// the whole list while no pair outside it can have come to touch. By the neighbour list's bound
// (neighbor_list.hpp) that holds while
//   2 M (1 + |dgamma|) + |dgamma| r_c < reach,
// M the sum, over the steps since the list was taken, of the largest motion (non-affine
// displacement plus the sweep of the spine tips) of any particle in a step, dgamma the strain since
// then. The neighbour list holds about 2.5 pairs per particle at skin 0.3, this one 2.0-2.3 at
// the reaches the integrator takes (IntegratorParams::near_reach): both force evaluations of a
// step and a sample's contact analysis run over fewer lanes.
#include <cmath>
#include <cstdint>
#include <vector>

namespace sphero {

struct NearList {
  double reach = 0.02;  // beyond touching (length units), of the next take
  bool valid = false;   // taken since the neighbour list was last built
  double motion = 0;    // M
  double strain = 0;    // total strain when taken
  long long takes = 0;  // statistics: how often taken
  // Taken from a NeighborList, whose order it keeps (first nondecreasing, first < second): what
  // lets the fast kernel hand out finished particles as it goes (ForcesDone, force_field.hpp).
  bool ordered = false;
  std::vector<std::int32_t> first, second;

  // Rounding in the motions and positions (about 1e-14 per step at L of a few hundred) and in the
  // distances: kept below reach by this margin.
  static constexpr double kMargin = 1e-9;

  // Whether the list still holds every touching pair after a further motion `extra` of every
  // particle, at total strain `strain_now` (r_c: the neighbour list's interaction range).
  bool holds(double extra, double strain_now, double rc) const {
    const double dg = std::abs(strain_now - strain);
    return valid && 2.0 * (motion + extra) * (1.0 + dg) + dg * rc + kMargin < reach;
  }
  // After a force evaluation that took it at total strain `at`.
  void taken(double at) {
    valid = true, motion = 0, strain = at;
    ++takes;
  }
  std::size_t size() const { return first.size(); }
};

}  // namespace sphero
