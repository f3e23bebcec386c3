#pragma once
// Plain-text configurations, for exchanging packings with other codes, and a text dump of the
// forces and stress of one configuration.
//
// Configuration file format (version 1)
// -------------------------------------
//   # sphero configuration v1: header "L <box length> gamma <Lees-Edwards strain> N ...
//   L 33.191249611883498 gamma 0.125 N 64
//   # x y theta R A
//   12.345678901234567 -3.2109876543210987 0.78539816339744828 0.5 0.5
//   ...                                   (N particle lines in all)
//
// - Lines starting with '#' (after optional blanks) are comments, and blank lines are ignored,
//   anywhere in the file. A trailing '\r' (Windows line ends) is ignored.
// - The first other line is the header: the keywords L, gamma and N, in this order, each followed
//   by its value, separated by blanks: L > 0 is the side of the square box; gamma, with
//   -1/2 <= gamma <= 1/2, the Lees-Edwards strain coordinate (the image one box up is shifted by
//   +gamma L in x; -1/2 is read as the equivalent +1/2); N >= 1 the number of particle lines.
// - Then exactly N lines of five numbers: x y theta R A = centre of mass (y measured from the box
//   centre), spine orientation in radians (unwrapped, any finite value), cap radius R > 0 and
//   spine half-length A >= 0 (A = 0 is a disk). Units: the small diameter 2 R_small = 1.
// - Numbers are anything strtod reads (decimal or hexadecimal floating point); non-finite values
//   are refused. The writer uses %.17g, so x, y, theta, R, A, L and gamma survive a write and a
//   read bit for bit.
// - Positions may lie in any periodic image; the reader wraps them into the central cell
//   (0 <= x < L, -L/2 <= y < L/2, Lees-Edwards across y) and sets the spine direction from theta.
//
// Every problem is refused with sphero::Error "configuration '<path>', line <n>: <problem>".
//
// Force dump format
// -----------------
//   # sphero force dump v1
//   # L <L> gamma <gamma> N <N> gdot <gdot> skin <skin>
//   # energy <total elastic energy> contacts <touching pairs>
//   # p_el xx xy yx yy: <4 numbers>       elastic stress tensor  (1/L^2) sum_pairs r_ij (x) F_ij
//   # p_dis xx xy yx yy: <4 numbers>      dissipative stress tensor (measure/stress.hpp)
//   # columns: i x y theta fx fy tau
//   0 <x> <y> <theta> <fx> <fy> <tau>     one line per particle: index, position, orientation,
//   ...                                   elastic force and torque (k_e = 1 units), %.17g
// The stress rows use the convention of measure/stress.hpp: (a (x) b)_ab = a_a b_b; the pressure
// is p = (xx + yy)/2 of the total p_el + p_dis.
#include <string>

#include "sphero/forces/force_field.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/measure/stress.hpp"

namespace sphero {

Configuration read_configuration(const std::string& path);
// Atomic (AtomicFile): a reader never sees half a file.
void write_configuration(const std::string& path, const Configuration& c);

// Formats the forces and stress of `c` (run/force_snapshot.hpp computes them; f must match c and
// carry its extras).
void write_force_dump(const std::string& path, const Configuration& c, const ForceResult& f,
                      const StressSample& s, double gdot, double skin);

}  // namespace sphero
