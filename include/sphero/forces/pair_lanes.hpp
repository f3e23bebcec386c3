#pragma once
// Blocks of pairs in lane arrays, evaluated by the pair law (pair_law.hpp) in a loop that the
// compiler vectorises: the block path of the fast force kernel and of the contact analysis. The
// loop calls the same PairLaw as the scalar paths, so each lane has the bits of the scalar law.
#include <limits>

#include "sphero/forces/pair_law.hpp"

namespace sphero {

inline constexpr int kPairLanes = 32;

// Particle data of the pairs of a block: lane k holds pair k (i and j).
struct PairLanesIn {
  alignas(64) double xi[kPairLanes], yi[kPairLanes], uxi[kPairLanes], uyi[kPairLanes];
  alignas(64) double Ai[kPairLanes], Ri[kPairLanes];
  alignas(64) double xj[kPairLanes], yj[kPairLanes], uxj[kPairLanes], uyj[kPairLanes];
  alignas(64) double Aj[kPairLanes], Rj[kPairLanes];
};

// flag: kLaneOrdinary (forces final, zero when apart), kLaneSpecial (touching near-parallel
// rods: evaluate_contact decides the midpoint rule), kLaneCrossed. Energy, image, distance,
// touch and r/d (inf where apart) are written only with the extras; near (1: crossed or spine
// distance below d + reach, the near list's test) only with kNear.
inline constexpr double kLaneOrdinary = 0.0, kLaneSpecial = 1.0, kLaneCrossed = 2.0;
struct PairLanesOut {
  alignas(64) double fx[kPairLanes], fy[kPairLanes], ti[kPairLanes], tj[kPairLanes];
  alignas(64) double flag[kPairLanes];
  alignas(64) double en[kPairLanes], dx[kPairLanes], dy[kPairLanes], r[kPairLanes];
  alignas(64) double touch[kPairLanes], rod[kPairLanes];
  alignas(64) double near[kPairLanes];
};

// What the first half of the closest approach (SpineApproach::candidates) leaves for the second,
// lane by lane: the nearest image too.
struct ApproachLanes {
  alignas(64) double dx[kPairLanes], dy[kPairLanes], q[kPairLanes], s[kPairLanes], t[kPairLanes];
  alignas(64) double wx[kPairLanes], wy[kPairLanes], x_cross[kPairLanes], sin_ij[kPairLanes];

  SPHERO_ALWAYS_INLINE void put(int k, const SpinePair& p, const SpineApproach& a) {
    dx[k] = p.dx, dy[k] = p.dy, q[k] = a.q, s[k] = a.s, t[k] = a.t, wx[k] = a.wx, wy[k] = a.wy;
    x_cross[k] = a.x_cross ? 1.0 : 0.0, sin_ij[k] = a.sin_ij;
  }
  SPHERO_ALWAYS_INLINE void take(int k, SpineApproach& a) const {
    a.q = q[k], a.s = s[k], a.t = t[k], a.wx = wx[k], a.wy = wy[k];
    a.x_cross = x_cross[k] != 0.0, a.sin_ij = sin_ij[k];
  }
};

// The pair law over a block in two loops: the nearest image and the candidates of the closest
// approach, then the distance, the contact test and the contact. The same operations as
// PairLaw::evaluate() lane by lane, so the same bits; the evaluations of the fast kernel got 5-7%
// faster than in one loop (N = 1024, alpha 0.01 to 4; a loop of its own for the square root
// between them won nothing).
// Separate input and output behind restrict pointers: the compiler then vectorises the loops
// without a run-time alias check (which it otherwise fails, falling back to scalar code).
template <bool kExtras, bool kNear = false>
inline void evaluate_lanes(const PairLanesIn* __restrict in, PairLanesOut* __restrict out,
                           const ImageFrame& frame, double reach = 0) {
  const PairLanesIn& l = *in;
  PairLanesOut& o = *out;
  const ImageFrame f = frame;
  ApproachLanes a;
  for (int k = 0; k < kPairLanes; ++k) {
    double dx = l.xi[k] - l.xj[k], dy = l.yi[k] - l.yj[k];
    f.nearest_image(dx, dy);
    const SpinePair p{dx, dy, l.uxi[k], l.uyi[k], l.uxj[k], l.uyj[k], l.Ai[k], l.Aj[k]};
    SpineApproach first;
    first.candidates(p);
    a.put(k, p, first);
  }
  for (int k = 0; k < kPairLanes; ++k) {
    const double dx = a.dx[k], dy = a.dy[k];
    PairLaw law({dx, dy, l.uxi[k], l.uyi[k], l.uxj[k], l.uyj[k], l.Ai[k], l.Aj[k]}, l.Ri[k],
                l.Rj[k]);
    a.take(k, law);
    law.distance(law.p);
    law.touch_test();
    law.contact();
    o.fx[k] = law.fx;
    o.fy[k] = law.fy;
    o.ti[k] = law.torque_i;
    o.tj[k] = law.torque_j;
    o.flag[k] = law.crossed ? kLaneCrossed : (law.near_parallel ? kLaneSpecial : kLaneOrdinary);
    if (kExtras) {
      o.en[k] = law.energy;
      o.dx[k] = dx;
      o.dy[k] = dy;
      o.r[k] = law.r;
      o.touch[k] = law.touching ? 1.0 : 0.0;
      o.rod[k] = law.touching ? law.r / law.d : std::numeric_limits<double>::infinity();
    }
    if (kNear) o.near[k] = (law.crossed | (law.r < law.d + reach)) ? 1.0 : 0.0;
  }
}

// The contacts of a block, classified (the contact analysis): status kContactApart,
// kContactTouching, kContactCrossed, or kContactMidpoint (evaluate_contact applies the rule);
// type as ContactType's value; |F|; force points, normal, stretches of touching lanes; wide:
// side-to-side with d - r > 2 min(A_i, A_j).
inline constexpr double kContactApart = 0.0, kContactTouching = 1.0, kContactCrossed = 2.0,
                        kContactMidpoint = 3.0;
struct ContactLanesOut {
  alignas(64) double status[kPairLanes], type[kPairLanes], force[kPairLanes], wide[kPairLanes];
  alignas(64) double dx[kPairLanes], dy[kPairLanes], s[kPairLanes], t[kPairLanes];
  alignas(64) double nx[kPairLanes], ny[kPairLanes];
  alignas(64) double lo_i[kPairLanes], hi_i[kPairLanes], lo_j[kPairLanes], hi_j[kPairLanes];
};

inline void classify_lanes(const PairLanesIn* __restrict in, ContactLanesOut* __restrict out,
                           const ImageFrame& frame) {
  const PairLanesIn& l = *in;
  ContactLanesOut& o = *out;
  const ImageFrame f = frame;
  for (int k = 0; k < kPairLanes; ++k) {
    double dx = l.xi[k] - l.xj[k], dy = l.yi[k] - l.yj[k];
    f.nearest_image(dx, dy);
    PairLaw law({dx, dy, l.uxi[k], l.uyi[k], l.uxj[k], l.uyj[k], l.Ai[k], l.Aj[k]}, l.Ri[k],
                l.Rj[k]);
    law.evaluate();
    law.classify();
    // Flat selects: they vectorise.
    const double touch_status = law.midpoint ? kContactMidpoint : kContactTouching;
    double status = law.crossed ? kContactCrossed : kContactApart;
    status = law.touching ? touch_status : status;
    o.status[k] = status;
    o.type[k] = law.side_to_side ? 2.0 : (law.tip_to_tip ? 0.0 : 1.0);
    o.force[k] = std::sqrt(law.fx * law.fx + law.fy * law.fy);
    const double amin = l.Aj[k] < l.Ai[k] ? l.Aj[k] : l.Ai[k];
    o.wide[k] = (law.side_to_side & (law.d - law.r > 2 * amin)) ? 1.0 : 0.0;
    o.dx[k] = dx;
    o.dy[k] = dy;
    o.s[k] = law.s;
    o.t[k] = law.t;
    o.nx[k] = law.nx;
    o.ny[k] = law.ny;
    o.lo_i[k] = law.lo_i;
    o.hi_i[k] = law.hi_i;
    o.lo_j[k] = law.lo_j;
    o.hi_j[k] = law.hi_j;
  }
}

}  // namespace sphero
