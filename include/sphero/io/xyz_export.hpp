#pragma once
// A configuration as extended XYZ, the format OVITO reads with every particle's shape and
// orientation, for looking at snapshots:
//   <N>
//   Lattice="L 0 0 gamma*L L 0 0 0 1" Origin="0 -L/2 -0.5" pbc="T T F"
//     Properties=species:S:1:pos:R:3:radius:R:1:aspherical_shape:R:3:orientation:R:4 ...
//   small|big x y 0 R R R 2A qx qy qz qw
// The cell is the Lees-Edwards one (the image one box up is shifted by gamma L in x), y measured
// from the box centre as in the code. OVITO maps aspherical_shape and orientation to its
// Aspherical Shape and Orientation properties; with the particle types' shape set to
// Spherocylinder it draws cap radius R (Aspherical Shape X) and cylinder length 2A (Z), the
// cylinder's axis (z) turned onto the spine direction (cos theta, sin theta, 0) by the quaternion
// (x, y, z, w) = (-sin theta, cos theta, 0, 1) / sqrt(2). Disks (A = 0) are spheres of radius R.
#include <string>

#include "sphero/geometry/configuration.hpp"

namespace sphero {

// Atomic (AtomicFile); `comment` (no quotes or line breaks) goes into the header line.
void write_extended_xyz(const std::string& path, const Configuration& c,
                        const std::string& comment);

}  // namespace sphero
