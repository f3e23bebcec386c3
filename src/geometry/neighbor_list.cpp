#include "sphero/geometry/neighbor_list.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "sphero/core/error.hpp"
#include "sphero/geometry/spine_geometry.hpp"

namespace sphero {
namespace {

constexpr int kLanes = 16;

// Candidate pairs in blocks of lanes, decided by the spine distance: crossed or
// r < R_i + R_j + skin, with the nearest image and the branch-free closest approach in a loop that
// vectorises. (closest_points, the branchy form, may round a pair at the cut-off differently:
// such a pair cannot touch before the list is rebuilt, and a pair that does not touch adds
// nothing to any sum.) A cheap test of the centres comes first: pairs whose centres are further
// apart than A_i + A_j + R_i + R_j + skin never enter the lanes. Kept pairs are appended in the
// order offered.
class PairDecider {
 public:
  PairDecider(const Configuration& c, double skin, std::vector<std::int32_t>& first,
              std::vector<std::int32_t>& second)
      : c_(c), frame_(c.box), skin_(skin), first_(first), second_(second) {}

  void offer(std::size_t i, std::size_t j) {
    double dx = c_.x[i] - c_.x[j], dy = c_.y[i] - c_.y[j];
    frame_.nearest_image(dx, dy);
    const double reach = c_.A[i] + c_.A[j] + c_.R[i] + c_.R[j] + skin_;
    // Written into the next lane whatever the test says, which only decides whether the lane is
    // taken (no branch to mispredict on about a third of the candidates).
    const int k = m_;
    l_.dx[k] = dx, l_.dy[k] = dy, l_.uxi[k] = c_.ux[i], l_.uyi[k] = c_.uy[i];
    l_.uxj[k] = c_.ux[j], l_.uyj[k] = c_.uy[j], l_.Ai[k] = c_.A[i], l_.Aj[k] = c_.A[j];
    l_.cut[k] = c_.R[i] + c_.R[j] + skin_;
    i_[k] = std::int32_t(i), j_[k] = std::int32_t(j);
    m_ += dx * dx + dy * dy < reach * reach;
    if (m_ == kLanes) flush();
  }

  // Decides the pairs still waiting (call once after the last offer).
  void flush() {
    if (m_ == 0) return;
    for (int k = m_; k < kLanes; ++k) {  // padding lanes repeat the first; not read back
      l_.dx[k] = l_.dx[0], l_.dy[k] = l_.dy[0], l_.uxi[k] = l_.uxi[0], l_.uyi[k] = l_.uyi[0];
      l_.uxj[k] = l_.uxj[0], l_.uyj[k] = l_.uyj[0], l_.Ai[k] = l_.Ai[0], l_.Aj[k] = l_.Aj[0];
      l_.cut[k] = l_.cut[0];
    }
    decide(&l_, keep_);
    for (int k = 0; k < m_; ++k)
      if (keep_[k] != 0.0) first_.push_back(i_[k]), second_.push_back(j_[k]);
    m_ = 0;
  }

 private:
  struct Lanes {
    alignas(64) double dx[kLanes], dy[kLanes], uxi[kLanes], uyi[kLanes];
    alignas(64) double uxj[kLanes], uyj[kLanes], Ai[kLanes], Aj[kLanes], cut[kLanes];
  };
  static void decide(const Lanes* __restrict l, double* __restrict keep) {
    for (int k = 0; k < kLanes; ++k) {
      SpineApproach a;
      a.find({l->dx[k], l->dy[k], l->uxi[k], l->uyi[k], l->uxj[k], l->uyj[k], l->Ai[k], l->Aj[k]});
      keep[k] = (a.crossed | (a.r < l->cut[k])) ? 1.0 : 0.0;
    }
  }

  const Configuration& c_;
  const ImageFrame frame_;
  const double skin_;
  std::vector<std::int32_t>& first_;
  std::vector<std::int32_t>& second_;
  Lanes l_;
  alignas(64) double keep_[kLanes];
  std::int32_t i_[kLanes], j_[kLanes];
  int m_ = 0;
};

}  // namespace

void brute_force_pairs(const Configuration& c, double skin, std::vector<std::int32_t>& first,
                       std::vector<std::int32_t>& second) {
  first.clear();
  second.clear();
  PairDecider decider(c, skin, first, second);
  for (std::size_t i = 0; i < c.size(); ++i)
    for (std::size_t j = i + 1; j < c.size(); ++j) decider.offer(i, j);
  decider.flush();
}

void NeighborList::build(const Configuration& c, double strain) {
  ref_.x = c.x;
  ref_.y = c.y;
  ref_.ux = c.ux;
  ref_.uy = c.uy;
  ref_.L = c.box.L;
  ref_.gamma = c.box.gamma;
  ref_.strain = strain;
  ++ref_.builds;
  build_pairs(c);
}

void NeighborList::restore(const Configuration& c, const Reference& ref) {
  ref_ = ref;
  Configuration at_build = c;
  at_build.x = ref.x;
  at_build.y = ref.y;
  at_build.ux = ref.ux;
  at_build.uy = ref.uy;
  at_build.box.L = ref.L;
  at_build.box.gamma = ref.gamma;
  build_pairs(at_build);
}

NeighborList::Grid NeighborList::grid(const Configuration& c, double skin) {
  Grid g;
  g.rc = 2.0 * c.max_reach() + skin;
  g.cells = static_cast<int>(std::floor(c.box.L / g.rc));
  return g;
}

void NeighborList::build_pairs(const Configuration& c) {
  const std::size_t n = c.size();
  const double L = c.box.L;
  const Grid g = grid(c, skin_);
  rc_ = g.rc;
  if (L < min_box_length(c.max_reach(), skin_))
    throw Error("neighbour list: box length " + std::to_string(L) +
                " is below twice the interaction range (" +
                std::to_string(min_box_length(c.max_reach(), skin_)) + ")");
  first_.clear();
  second_.clear();
  const int nc = g.cells;
  if (nc < 3) {
    brute_force_pairs(c, skin_, first_, second_);
    return;
  }
  const double cw = L / nc;
  // Bin wrapped copies (the Heun predictor is not wrapped).
  wx_.assign(c.x.begin(), c.x.end());
  wy_.assign(c.y.begin(), c.y.end());
  for (std::size_t i = 0; i < n; ++i) c.box.wrap(wx_[i], wy_[i]);
  auto col_of = [&](double x) { return std::min(nc - 1, std::max(0, int(std::floor(x / cw)))); };
  auto row_of = [&](double y) {
    return std::min(nc - 1, std::max(0, int(std::floor((y + 0.5 * L) / cw))));
  };
  cell_head_.assign(std::size_t(nc) * nc, -1);
  cell_next_.assign(n, -1);
  // Insert in reverse so each cell lists its particles in increasing index order.
  for (std::size_t k = n; k-- > 0;) {
    const std::size_t cell = std::size_t(row_of(wy_[k])) * nc + col_of(wx_[k]);
    cell_next_[k] = cell_head_[cell];
    cell_head_[cell] = static_cast<std::int32_t>(k);
  }
  const double shear = c.box.gamma * L;
  PairDecider decider(c, skin_, first_, second_);
  for (std::size_t i = 0; i < n; ++i) {
    const int row_i = row_of(wy_[i]);
    for (int dr = -1; dr <= 1; ++dr) {
      int row = row_i + dr;
      double xs = wx_[i];
      if (row < 0)
        row += nc, xs += shear;  // images one box down sit at x - gamma L
      else if (row >= nc)
        row -= nc, xs -= shear;  // images one box up sit at x + gamma L
      const int c_lo = int(std::floor((xs - rc_) / cw));
      const int c_hi = int(std::floor((xs + rc_) / cw));
      const int ncols = std::min(nc, c_hi - c_lo + 1);
      for (int k = 0; k < ncols; ++k) {
        const int col = ((c_lo + k) % nc + nc) % nc;
        for (int j = cell_head_[std::size_t(row) * nc + col]; j >= 0; j = cell_next_[j]) {
          if (std::size_t(j) > i) decider.offer(i, std::size_t(j));
        }
      }
    }
  }
  decider.flush();
  // The three rows are searched independently: sort each i's partners so the order (and hence
  // the force summation order) depends only on the configuration.
  std::size_t b = 0;
  while (b < first_.size()) {
    std::size_t e = b;
    while (e < first_.size() && first_[e] == first_[b]) ++e;
    std::sort(second_.begin() + b, second_.begin() + e);
    b = e;
  }
}

TopTwo top_two(const double* m, std::size_t n) {
  // Eight lanes (a GCC/Clang vector type: one AVX-512 register, or what the target has), each
  // with its own two largest, merged at the end. Per lane, with v the new value,
  // m1' = max(m1, v), m2' = max(m2, min(m1, v)) is the branchy update written with selects. Four
  // sets of lanes take 32 values at a time: one set's updates form a chain of selects that would
  // otherwise bound the loop.
  typedef double Lanes __attribute__((vector_size(64)));
  constexpr std::size_t kLanes = sizeof(Lanes) / sizeof(double), kSets = 4;
  const Lanes inf = {INFINITY, INFINITY, INFINITY, INFINITY,
                     INFINITY, INFINITY, INFINITY, INFINITY};
  Lanes a1[kSets] = {}, a2[kSets] = {};
  const auto update = [&inf](Lanes& l1, Lanes& l2, const double* p) {
    Lanes v;
    std::memcpy(&v, p, sizeof v);
    v = v == v ? v : inf;
    const Lanes lo = l1 < v ? l1 : v;
    l1 = l1 < v ? v : l1;
    l2 = l2 < lo ? lo : l2;
  };
  std::size_t i = 0;
  for (; i + kSets * kLanes <= n; i += kSets * kLanes)
    for (std::size_t q = 0; q < kSets; ++q) update(a1[q], a2[q], m + i + q * kLanes);
  for (; i + kLanes <= n; i += kLanes) update(a1[0], a2[0], m + i);
  TopTwo t;
  auto add = [&t](double v) {
    v = v == v ? v : INFINITY;
    if (v > t.m2) {
      if (v > t.m1)
        t.m2 = t.m1, t.m1 = v;
      else
        t.m2 = v;
    }
  };
  for (std::size_t q = 0; q < kSets; ++q)
    for (std::size_t k = 0; k < kLanes; ++k) add(a1[q][k]), add(a2[q][k]);
  for (; i < n; ++i) add(m[i]);
  return t;
}

bool NeighborList::needs_rebuild(const Configuration& c, const std::vector<double>& dnx,
                                 const std::vector<double>& dny, double strain) const {
  const std::size_t n = c.size();
  motion_.resize(n);
  const double* ux = c.ux.data();
  const double* uy = c.uy.data();
  const double* rx = ref_.ux.data();
  const double* ry = ref_.uy.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double ex = ux[i] - rx[i], ey = uy[i] - ry[i];
    motion_[i] =
        std::sqrt(dnx[i] * dnx[i] + dny[i] * dny[i]) + c.A[i] * std::sqrt(ex * ex + ey * ey);
  }
  const TopTwo t = top_two(motion_.data(), n);  // NaN forces a rebuild, where it is reported
  return bound_reached(t.m1, t.m2, strain);
}

}  // namespace sphero
