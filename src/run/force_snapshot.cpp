#include "sphero/run/force_snapshot.hpp"

#include <sstream>

#include "sphero/core/error.hpp"
#include "sphero/dynamics/equations_of_motion.hpp"
#include "sphero/geometry/neighbor_list.hpp"

namespace sphero {

ForceSnapshot force_snapshot(const Configuration& c, double gdot, double skin) {
  NeighborList nl(skin);
  nl.build(c, 0.0);
  ForceSnapshot s;
  compute_forces(c, nl, KernelKind::Reference, Extras::Yes, s.forces);
  if (s.forces.crossed()) {
    std::ostringstream m;
    m << "the spines of particles " << s.forces.crossed_i << " and " << s.forces.crossed_j
      << " cross; forces are undefined";
    throw Error(m.str());
  }
  const Mobility mob = Mobility::of(c);
  Rates r;
  compute_rates(c, s.forces, mob, gdot, r);
  s.stress = sample_stress(c, s.forces, r, mob, gdot);
  return s;
}

}  // namespace sphero
