#pragma once
// The contacts of one configuration, classified (SPEC sections 1 and 2): type, force, where each
// particle is touched, contact number Z with and without rattlers.
//
// Where a contact touches particle p (spine point P_p = r_p + s u_p, surface point S = P_i - R_i n
// on i and S = P_j + R_j n on j, n from j towards i): in p's frame (e = u, e_perp = (-uy, ux))
//   vartheta = atan2((S - r).e_perp, (S - r).e) mod pi,
// and the arc coordinate lambda of ContactLocationHistogram (units of R). A contact is on a flat
// side when its spine point lies strictly inside the spine (Contact::on_flat_*), and always for a
// side-to-side contact; which flat side is the sign of (S - r).e_perp, i.e. of -n.e_perp on i and
// +n.e_perp on j (0 counts as +). A side-to-side contact is spread over its stretch [lo, hi]
// (Contact::on_i / on_j) on the flat side facing the other particle.
//
// Z = 2 (n_tt + n_ts + 2 n_ss) / N (a side-to-side contact counts twice); Z without rattlers is the
// same over contacts among non-rattlers, divided by their number (NaN if none is left).
// Rattlers: a particle is one when its contact count (side-to-side weighted by side_weight, 1 or
// 2) among the remaining particles is below 3, unless it has remaining contacts on both of its
// flat sides. Removal proceeds in rounds (all rattlers of a round removed at once, then counts
// updated) until a round finds none. Counts only fall and flat-side contacts only disappear as
// particles are removed, so the result is the largest set in which no particle is a rattler, the
// same in any order; rounds only label it. For disks (A = 0) no contact lies on a flat side.
// Contact types of disks are meaningless (types_defined = false: fractions are NaN).
#include <array>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphero/forces/contact.hpp"
#include "sphero/geometry/configuration.hpp"
#include "sphero/geometry/neighbor_list.hpp"

namespace sphero {

struct ContactAnalysisOptions {
  int side_weight = 2;    // weight of a side-to-side contact in the rattler count: 1 or 2
  void validate() const;  // Error naming the field
};

// Where a contact touches one of its particles.
struct ContactEnd {
  double arc = 0;                 // arc coordinate lambda of S, units of R, [0, pi + 2 alpha)
  double arc_lo = 0, arc_hi = 0;  // side-to-side: the stretch on the facing flat side; else arc
  double sa = 1, sb = 0;          // S - r in the particle frame: along e and along e_perp
  int flat_side = 0;              // +1 / -1: on the flat side with (S - r).e_perp > 0 / < 0; 0: cap
  // Polar angle of S in the particle frame, [0, pi) (computed on demand: the measurement itself
  // needs only exp(2 i vartheta)).
  double vartheta() const;
  // exp(2 i vartheta), from S - r without trig.
  std::complex<double> e2() const {
    const double q = sa * sa + sb * sb;
    return {(sa - sb) * (sa + sb) / q, 2 * sa * sb / q};
  }
};

// One touching pair: only what the later stages read (the full contact law of a pair is
// evaluate_contact's, recomputed where needed).
struct ContactRecord {
  std::int32_t i = 0, j = 0;
  ContactType type = ContactType::TipToTip;
  double force = 0;  // |F_ij| = (1/d)(1 - r/d)
  ContactEnd at_i, at_j;
  // Weight in Z: 2 for side-to-side, else 1.
  int z_weight() const { return 1 + int(type == ContactType::SideToSide); }
};

struct ContactSample {
  std::size_t num_particles = 0;
  std::vector<ContactRecord> contacts;
  bool types_defined = false;            // every particle has A > 0
  std::array<std::size_t, 3> by_type{};  // indexed by ContactType
  std::size_t wide_side_to_side = 0;     // side-to-side with d - r > 2 min(A_i, A_j) (diagnostic)
  // Rattlers (find_rattlers).
  std::vector<std::uint8_t> rattler;  // per particle
  std::vector<int> removal_round;     // round that removed it (1, 2, ...); 0 if kept
  std::size_t num_rattlers = 0;
  int rounds = 0;                     // rounds that removed someone
  double weighted_contacts_all = 0;   // sum of z_weight over all contacts
  double weighted_contacts_kept = 0;  // sum of z_weight over contacts among non-rattlers
  // Scratch of find_rattlers, kept between samples to reuse its storage (no state).
  struct RattlerScratch {
    std::vector<int> count, upper, lower;
    std::vector<std::uint32_t> start, adj, fill;
    std::vector<std::uint32_t> current, next;
  } scratch;

  double weighted_contacts() const { return weighted_contacts_all; }
  double z() const;                   // 2 sum z_weight / N (NaN for N = 0)
  double z_without_rattlers() const;  // 2 weighted_contacts_kept / (N - N_r), NaN if no one left
  double rattler_fraction() const;    // N_r / N
  // Fraction of a type among contacts, side-to-side with double weight:
  // 2 n_ss / (2 n_ss + n_ts + n_tt) etc. NaN if !types_defined or no contacts.
  double type_fraction(ContactType t) const;
};

// Where contact `law` touches particle p: spine parameter sp of the force point, offset
// o = S - P (lab frame), spine direction u, shape (R, A), the side-to-side stretch [lo, hi] of
// p's spine (used when side_to_side) and whether the force point is strictly inside. Branch-free
// code that the blocks of analyze_contacts run too (the same bits on both paths).
ContactEnd contact_end(double sp, double ox, double oy, double ux, double uy, double R, double A,
                       bool side_to_side, bool on_flat, const Stretch& stretch);

// Every touching pair among the given candidate pairs, classified. Pairs whose spines cross
// throw sphero::Error naming them. Rattlers are found with options.side_weight.
ContactSample analyze_contacts(const Configuration& c, const std::vector<std::int32_t>& first,
                               const std::vector<std::int32_t>& second,
                               const ContactAnalysisOptions& options = {});
// The same into `out`, reusing its storage (for repeated sampling).
void analyze_contacts(const Configuration& c, const std::vector<std::int32_t>& first,
                      const std::vector<std::int32_t>& second,
                      const ContactAnalysisOptions& options, ContactSample& out);
// The same over the neighbour list (it holds every touching pair).
ContactSample analyze_contacts(const Configuration& c, const NeighborList& nl,
                               const ContactAnalysisOptions& options = {});

// Fills rattler, removal_round, num_rattlers, rounds, weighted_contacts_all and
// weighted_contacts_kept of s from its contacts. O(N + contacts).
void find_rattlers(ContactSample& s, int side_weight);

}  // namespace sphero
