#include "sphero/measure/contact_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sphero/core/atan2.hpp"
#include "sphero/core/error.hpp"
#include "sphero/forces/pair_gather.hpp"
#include "sphero/geometry/shape.hpp"

namespace sphero {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kHalfPi = 0.5 * kPi;

}  // namespace

void ContactAnalysisOptions::validate() const {
  if (side_weight != 1 && side_weight != 2)
    throw Error("contact analysis: side_weight must be 1 or 2, got " + std::to_string(side_weight));
}

namespace {

// One contact end, without branches: contact_end calls it once, the contact analysis' blocks in
// a loop over lanes that vectorises (atan2_poly instead of libm's atan2, which was a quarter of
// a sample), so every path gets the same bits. side: +-1 by the sign of (S - r).e_perp; flat:
// 1 when the end lies on that flat side.
struct EndLane {
  double arc, arc_lo, arc_hi, sa, sb, side, flat;
};

inline EndLane end_lane(double sp, double ox, double oy, double ux, double uy, double R, double A,
                        bool side_to_side, bool on_flat, double st_lo, double st_hi) {
  using lane::clamp;
  const double oa = ox * ux + oy * uy;   // offset S - P along e = u
  const double ob = -ox * uy + oy * ux;  // and along e_perp = (-uy, ux)
  const double sa = sp + oa, sb = ob;
  const double alpha = R > 0 ? A / R : 0.0, c0 = kHalfPi + alpha, H = kPi + 2 * alpha;
  const double side = ob >= 0 ? 1.0 : -1.0;
  // Upper side (x, R): lambda = pi/2 + alpha - x/R; the lower side folds onto the upper at -x.
  const double flat_arc = clamp(c0 - side * sp / R, kHalfPi, kHalfPi + 2 * alpha);
  // On a cap: fold the lower half onto the upper (point reflection: the other end, -o).
  const bool fold = (sb < 0) | ((sb == 0) & (sa < 0));
  const double s = fold ? -sp : sp, fa = fold ? -oa : oa, fb = fold ? -ob : ob;
  const double phi = atan2_poly(fb, fa);  // angle about the cap centre, [0, pi] after folding
  const double right = kHalfPi < phi ? kHalfPi : phi;               // min(phi, pi/2)
  const double left = (phi < kHalfPi ? kHalfPi : phi) + 2 * alpha;  // max(phi, pi/2) + 2 alpha
  const double lam = A > 0 ? (s > 0 ? right : left) : phi;          // disk: lambda = vartheta
  const double cap_arc = (lam > 0) & (lam < H) ? lam : 0.0;
  const double arc = on_flat ? flat_arc : cap_arc;
  // Side-to-side: spread over the stretch of the flat side facing the other particle.
  const bool empty = !(st_lo < st_hi);
  const double lo = empty ? clamp(sp, -A, A) : st_lo, hi = empty ? lo : st_hi;
  const double arc_lo = side > 0 ? c0 - hi / R : c0 + lo / R;
  const double arc_hi = side > 0 ? c0 - lo / R : c0 + hi / R;
  return {arc,  side_to_side ? arc_lo : arc,         side_to_side ? arc_hi : arc, sa, sb,
          side, (on_flat | side_to_side) ? 1.0 : 0.0};
}

ContactEnd to_end(const EndLane& l) {
  ContactEnd e;
  e.arc = l.arc;
  e.arc_lo = l.arc_lo;
  e.arc_hi = l.arc_hi;
  e.sa = l.sa;
  e.sb = l.sb;
  e.flat_side = int(l.flat * l.side);  // flat is 0 or 1: no branch, which would mispredict
  return e;
}

// Both contact ends of a block's lanes (0: on i, 1: on j), from the classified lanes.
struct EndLanesOut {
  alignas(64) double arc[2][kPairLanes], arc_lo[2][kPairLanes], arc_hi[2][kPairLanes];
  alignas(64) double sa[2][kPairLanes], sb[2][kPairLanes], side[2][kPairLanes];
  alignas(64) double flat[2][kPairLanes];
  EndLane at(int p, int k) const {
    return {arc[p][k], arc_lo[p][k], arc_hi[p][k], sa[p][k], sb[p][k], side[p][k], flat[p][k]};
  }
  void set(int p, int k, const EndLane& e) {
    arc[p][k] = e.arc, arc_lo[p][k] = e.arc_lo, arc_hi[p][k] = e.arc_hi;
    sa[p][k] = e.sa, sb[p][k] = e.sb, side[p][k] = e.side, flat[p][k] = e.flat;
  }
};

// Restrict pointers: the loop then vectorises without a run-time alias check.
void end_lanes(const PairLanesIn* __restrict in, const ContactLanesOut* __restrict lanes,
               EndLanesOut* __restrict out) {
  const PairLanesIn& l = *in;
  const ContactLanesOut& c = *lanes;
  EndLanesOut& o = *out;
  for (int k = 0; k < kPairLanes; ++k) {
    const bool ss = c.type[k] == 2.0;
    const double nx = c.nx[k], ny = c.ny[k], sk = c.s[k], tk = c.t[k];
    o.set(0, k,
          end_lane(sk, -l.Ri[k] * nx, -l.Ri[k] * ny, l.uxi[k], l.uyi[k], l.Ri[k], l.Ai[k], ss,
                   std::abs(sk) < l.Ai[k], c.lo_i[k], c.hi_i[k]));
    o.set(1, k,
          end_lane(tk, l.Rj[k] * nx, l.Rj[k] * ny, l.uxj[k], l.uyj[k], l.Rj[k], l.Aj[k], ss,
                   std::abs(tk) < l.Aj[k], c.lo_j[k], c.hi_j[k]));
  }
}

}  // namespace

ContactEnd contact_end(double sp, double ox, double oy, double ux, double uy, double R, double A,
                       bool side_to_side, bool on_flat, const Stretch& stretch) {
  return to_end(end_lane(sp, ox, oy, ux, uy, R, A, side_to_side, on_flat, stretch.lo, stretch.hi));
}

double ContactEnd::vartheta() const {
  double v = std::atan2(sb, sa);
  if (v < 0) v += kPi;
  if (v >= kPi) v -= kPi;
  return v;
}

double ContactSample::z() const {
  return num_particles > 0 ? 2 * weighted_contacts() / double(num_particles) : kNaN;
}

double ContactSample::z_without_rattlers() const {
  const std::size_t kept = num_particles - num_rattlers;
  return kept > 0 ? 2 * weighted_contacts_kept / double(kept) : kNaN;
}

double ContactSample::rattler_fraction() const {
  return num_particles > 0 ? double(num_rattlers) / double(num_particles) : kNaN;
}

double ContactSample::type_fraction(ContactType t) const {
  const double ss = 2.0 * double(by_type[std::size_t(ContactType::SideToSide)]);
  const double total = ss + double(by_type[std::size_t(ContactType::TipToSide)]) +
                       double(by_type[std::size_t(ContactType::TipToTip)]);
  if (!types_defined || !(total > 0)) return kNaN;
  return (t == ContactType::SideToSide ? ss : double(by_type[std::size_t(t)])) / total;
}

ContactSample analyze_contacts(const Configuration& c, const std::vector<std::int32_t>& first,
                               const std::vector<std::int32_t>& second,
                               const ContactAnalysisOptions& options) {
  ContactSample s;
  analyze_contacts(c, first, second, options, s);
  return s;
}

namespace {

[[noreturn]] void crossed_error(std::size_t i, std::size_t j) {
  throw Error("contact analysis: the spines of particles " + std::to_string(i) + " and " +
              std::to_string(j) + " cross");
}

// A touching pair: the full contact law and both contact ends.
void add_contact(const Configuration& c, std::size_t i, std::size_t j, double dx, double dy,
                 ContactSample& s) {
  const SpinePair pair{dx, dy, c.ux[i], c.uy[i], c.ux[j], c.uy[j], c.A[i], c.A[j]};
  Contact law;
  const ContactStatus st = evaluate_contact(pair, c.R[i], c.R[j], law);
  if (st == ContactStatus::Crossed) crossed_error(i, j);
  if (st == ContactStatus::Apart) return;
  ContactRecord& r = s.contacts.emplace_back();
  r.i = std::int32_t(i);
  r.j = std::int32_t(j);
  r.type = law.type;
  r.force = std::sqrt(law.fx * law.fx + law.fy * law.fy);  // no overflow possible
  const bool ss = law.type == ContactType::SideToSide;
  r.at_i = contact_end(law.s, -c.R[i] * law.nx, -c.R[i] * law.ny, c.ux[i], c.uy[i], c.R[i], c.A[i],
                       ss, law.on_flat_i, law.on_i);
  r.at_j = contact_end(law.t, c.R[j] * law.nx, c.R[j] * law.ny, c.ux[j], c.uy[j], c.R[j], c.A[j],
                       ss, law.on_flat_j, law.on_j);
  ++s.by_type[std::size_t(law.type)];
  if (ss && law.d - law.r > 2 * std::min(c.A[i], c.A[j])) ++s.wide_side_to_side;
}

}  // namespace

void analyze_contacts(const Configuration& c, const std::vector<std::int32_t>& first,
                      const std::vector<std::int32_t>& second,
                      const ContactAnalysisOptions& options, ContactSample& s) {
  options.validate();
  if (first.size() != second.size()) throw Error("contact analysis: pair lists differ in length");
  const std::size_t n = c.size(), npairs = first.size();
  // The checks as one reduction that vectorises; the loop that names the pair only on failure.
  bool bad = false;
  for (std::size_t k = 0; k < npairs; ++k) {
    const std::size_t i = std::size_t(first[k]), j = std::size_t(second[k]);
    bad |= (i >= n) | (j >= n) | (i == j);
  }
  for (std::size_t k = 0; bad && k < npairs; ++k) {
    const std::size_t i = std::size_t(first[k]), j = std::size_t(second[k]);
    if (i >= n || j >= n || i == j)
      throw Error("contact analysis: bad pair (" + std::to_string(i) + ", " + std::to_string(j) +
                  ")");
  }
  s.num_particles = n;
  s.contacts.clear();
  s.by_type = {};
  s.wide_side_to_side = 0;
  s.types_defined = n > 0;
  for (std::size_t p = 0; p < n; ++p) s.types_defined &= c.A[p] > 0;
  // The pair law, its classification and the contact ends in blocks (they vectorise); the
  // midpoint rule through evaluate_contact and contact_end (the same functions: the same bits).
  const ImageFrame frame(c.box);
  thread_local std::vector<ParticleRecord> records;
  pack_records(c, records);
  PairLanesIn in;
  ContactLanesOut out;
  EndLanesOut ends;
  for (std::size_t b = 0; b < npairs; b += kPairLanes) {
    const int m = int(std::min<std::size_t>(kPairLanes, npairs - b));
    gather_block(records.data(), first.data() + b, second.data() + b, m, in);
    classify_lanes(&in, &out, frame);
    end_lanes(&in, &out, &ends);
    for (int k = 0; k < m; ++k) {
      if (out.status[k] == kContactApart) continue;
      const std::size_t i = std::size_t(first[b + k]), j = std::size_t(second[b + k]);
      if (out.status[k] == kContactCrossed) crossed_error(i, j);
      if (out.status[k] == kContactMidpoint) {
        add_contact(c, i, j, out.dx[k], out.dy[k], s);
        continue;
      }
      ContactRecord& r = s.contacts.emplace_back();
      r.i = std::int32_t(i);
      r.j = std::int32_t(j);
      r.type = ContactType(int(out.type[k]));
      r.force = out.force[k];
      r.at_i = to_end(ends.at(0, k));
      r.at_j = to_end(ends.at(1, k));
      ++s.by_type[std::size_t(r.type)];
      s.wide_side_to_side += out.wide[k] != 0.0;
    }
  }
  find_rattlers(s, options.side_weight);
}

ContactSample analyze_contacts(const Configuration& c, const NeighborList& nl,
                               const ContactAnalysisOptions& options) {
  return analyze_contacts(c, nl.first(), nl.second(), options);
}

void find_rattlers(ContactSample& s, int side_weight) {
  const std::size_t n = s.num_particles, nc = s.contacts.size();
  ContactSample::RattlerScratch& w = s.scratch;
  std::vector<int>&count = w.count, &upper = w.upper, &lower = w.lower;
  std::vector<std::uint32_t>&start = w.start, &adj = w.adj, &fill = w.fill;
  count.assign(n, 0);
  upper.assign(n, 0);
  lower.assign(n, 0);
  start.assign(n + 1, 0);
  const auto weight = [&](const ContactRecord& r) {
    return r.type == ContactType::SideToSide ? side_weight : 1;
  };
  // Without branches: the sides of a sample's contacts are random (they mispredicted half the
  // time).
  const auto tally = [&](std::size_t p, const ContactEnd& e, int sign) {
    upper[p] += sign * int(e.flat_side > 0);
    lower[p] += sign * int(e.flat_side < 0);
  };
  // Sums in locals: a member would be stored and reloaded at every contact (the stores may alias).
  double all = 0;
  for (const ContactRecord& r : s.contacts) {
    const std::size_t i = std::size_t(r.i), j = std::size_t(r.j);
    ++start[i + 1], ++start[j + 1];
    count[i] += weight(r);
    count[j] += weight(r);
    tally(i, r.at_i, 1);
    tally(j, r.at_j, 1);
    all += r.z_weight();
  }
  s.weighted_contacts_all = all;
  const auto is_rattler = [&](std::size_t p) {
    return count[p] < 3 && !(upper[p] > 0 && lower[p] > 0);
  };

  s.removal_round.assign(n, 0);
  s.rattler.assign(n, 0);
  std::vector<std::uint32_t>&current = w.current, &next = w.next;
  current.clear();
  next.clear();
  for (std::size_t p = 0; p < n; ++p)
    if (is_rattler(p)) s.removal_round[p] = 1, current.push_back(std::uint32_t(p));
  s.rounds = 0;
  s.num_rattlers = 0;
  // No rattler (dense packings, most samples): every contact is kept, and the same integers sum
  // to the same value.
  s.weighted_contacts_kept = all;
  if (current.empty()) return;

  // Each particle's contacts (CSR) for the rounds.
  for (std::size_t p = 0; p < n; ++p) start[p + 1] += start[p];
  adj.resize(2 * nc);
  fill.assign(start.begin(), start.end() - 1);
  for (std::size_t k = 0; k < nc; ++k) {
    const ContactRecord& r = s.contacts[k];
    adj[fill[std::size_t(r.i)]++] = std::uint32_t(k);
    adj[fill[std::size_t(r.j)]++] = std::uint32_t(k);
  }
  int round = 0;
  while (!current.empty()) {
    ++round;
    next.clear();
    for (const std::uint32_t p : current) {
      for (std::uint32_t a = start[p]; a < start[p + 1]; ++a) {
        const ContactRecord& r = s.contacts[adj[a]];
        const bool p_is_i = std::uint32_t(r.i) == p;
        const std::size_t q = std::size_t(p_is_i ? r.j : r.i);
        if (s.removal_round[q] != 0) continue;  // already going
        count[q] -= weight(r);
        tally(q, p_is_i ? r.at_j : r.at_i, -1);
        if (is_rattler(q)) s.removal_round[q] = round + 1, next.push_back(std::uint32_t(q));
      }
    }
    current.swap(next);
  }
  s.rounds = round;
  std::size_t rattlers = 0;
  for (std::size_t p = 0; p < n; ++p) {
    s.rattler[p] = std::uint8_t(s.removal_round[p] != 0);
    rattlers += s.rattler[p];
  }
  s.num_rattlers = rattlers;
  double kept = 0;  // a sum of small integers: adding the zeros is exact
  for (const ContactRecord& r : s.contacts)
    kept += double(r.z_weight() * int(!s.rattler[std::size_t(r.i)] & !s.rattler[std::size_t(r.j)]));
  s.weighted_contacts_kept = kept;
}

}  // namespace sphero
