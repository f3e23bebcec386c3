#pragma once
// Forces, torques and stress of one configuration without stepping (what -force_dump writes):
// a fresh neighbour list, the reference kernel with extras, the rates at strain rate gdot, and
// sample_stress on them. The reference kernel is the plain pair-by-pair contact law, so a dump is
// an independent check of whatever fast path a run uses.
#include "sphero/forces/force_field.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/measure/stress.hpp"

namespace sphero {

struct ForceSnapshot {
  ForceResult forces;  // with extras: energy, virial, contact counts
  StressSample stress;
};

// Throws sphero::Error when the box is too small for the nearest-image rule ("neighbour list:
// ...") or two spines cross ("the spines of particles i and j cross; forces are undefined").
ForceSnapshot force_snapshot(const Configuration& c, double gdot, double skin);

}  // namespace sphero
