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
    double dx, dy;
    const bool near = centres_near(frame_, c_.x[i], c_.y[i], c_.x[j], c_.y[j], c_.A[i], c_.A[j],
                                   c_.R[i], c_.R[j], skin_, dx, dy);
    // Written into the next lane whatever the test says, which only decides whether the lane is
    // taken (no branch to mispredict on about a third of the candidates).
    write(i, j, dx, dy);
    m_ += near;
    if (m_ == kLanes) flush();
  }

  // A candidate that passed the centre test, with its nearest image.
  void take(std::size_t i, std::size_t j, double dx, double dy) {
    write(i, j, dx, dy);
    if (++m_ == kLanes) flush();
  }

  // The centre test: the nearest image (dx, dy) of r_i - r_j, and whether the centres are
  // closer than A_i + A_j + R_i + R_j + skin. Every path that offers pairs computes it so.
  SPHERO_ALWAYS_INLINE static bool centres_near(const ImageFrame& frame, double xi, double yi,
                                                double xj, double yj, double Ai, double Aj,
                                                double Ri, double Rj, double skin, double& dx,
                                                double& dy) {
    dx = xi - xj, dy = yi - yj;
    frame.nearest_image(dx, dy);
    const double reach = Ai + Aj + Ri + Rj + skin;
    return dx * dx + dy * dy < reach * reach;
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
  void write(std::size_t i, std::size_t j, double dx, double dy) {
    const int k = m_;
    l_.dx[k] = dx, l_.dy[k] = dy, l_.uxi[k] = c_.ux[i], l_.uyi[k] = c_.uy[i];
    l_.uxj[k] = c_.ux[j], l_.uyj[k] = c_.uy[j], l_.Ai[k] = c_.A[i], l_.Aj[k] = c_.A[j];
    l_.cut[k] = c_.R[i] + c_.R[j] + skin_;
    i_[k] = std::int32_t(i), j_[k] = std::int32_t(j);
  }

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

void NeighborList::bin_by_cell(const Configuration& c, const Grid& g, CellBins& out) {
  const std::size_t n = c.size();
  const double L = c.box.L;
  const int nc = g.cells;
  const double cw = L / nc;
  out.wx.resize(n);
  out.wy.resize(n);
  out.cell.resize(n);
  out.start.assign(std::size_t(nc) * std::size_t(nc) + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    double x = c.x[i], y = c.y[i];
    if (!(std::isfinite(x) && std::isfinite(y))) x = y = 0;
    c.box.wrap(x, y);  // the Heun predictor is not wrapped
    const int col = std::min(nc - 1, std::max(0, int(std::floor(x / cw))));
    const int row = std::min(nc - 1, std::max(0, int(std::floor((y + 0.5 * L) / cw))));
    out.wx[i] = x, out.wy[i] = y;
    out.cell[i] = row * nc + col;
    ++out.start[std::size_t(out.cell[i]) + 1];
  }
  for (std::size_t k = 1; k < out.start.size(); ++k) out.start[k] += out.start[k - 1];
}

NeighborList::Grid NeighborList::grid(const Configuration& c, double skin) {
  Grid g;
  g.rc = 2.0 * c.max_reach() + skin;
  g.cells = static_cast<int>(std::floor(c.box.L / g.rc));
  return g;
}

namespace {

// The particles of a build sorted by cell, with what the centre test reads (build_pairs).
struct CellSorted {
  const double *x, *y, *A, *R, *j;  // j: the particle's index (exact in a double)
};

// Candidates the centre test takes at a time: the cell-sorted arrays have this many entries to
// spare at the end, so that a range is scanned in whole vectors. A range is a few cells, some 20
// candidates, and a loop of unknown length would leave a scalar remainder about as long as its
// vector part.
constexpr std::size_t kScanLanes = 8;

// The candidates [a, b) of the cell-sorted arrays for partner j > i of particle i: the centre
// test in whole vectors, a chunk at a time (the lanes past b are not read back), then the pairs
// that pass to the decider.
SPHERO_ALWAYS_INLINE void scan_candidates(const Configuration& c, const ImageFrame& frame,
                                          double skin, const CellSorted& s, std::size_t i,
                                          std::size_t a, std::size_t b, PairDecider& decider) {
  constexpr std::size_t kChunk = 64;
  alignas(64) double dxs[kChunk], dys[kChunk], take[kChunk];
  const double xi = c.x[i], yi = c.y[i], Ai = c.A[i], Ri = c.R[i], di = double(i);
  for (std::size_t lo = a; lo < b; lo += kChunk) {
    const std::size_t m = std::min(kChunk, b - lo);
    const double *x = s.x + lo, *y = s.y + lo, *A = s.A + lo, *R = s.R + lo, *j = s.j + lo;
    for (std::size_t g = 0; g < m; g += kScanLanes) {
      for (std::size_t l = 0; l < kScanLanes; ++l) {
        const std::size_t k = g + l;
        double dx, dy;
        const bool near =
            PairDecider::centres_near(frame, xi, yi, x[k], y[k], Ai, A[k], Ri, R[k], skin, dx, dy);
        dxs[k] = dx, dys[k] = dy;
        take[k] = (near & (j[k] > di)) ? 1.0 : 0.0;
      }
    }
    for (std::size_t k = 0; k < m; ++k)
      if (take[k] != 0.0) decider.take(i, std::size_t(j[k]), dxs[k], dys[k]);
  }
}

}  // namespace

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
  if (g.cells < 3) {
    brute_force_pairs(c, skin_, first_, second_);
    return;
  }
  const int nc = g.cells;
  const double cw = L / nc;
  // The particles sorted by cell (within a cell by index), with what the centre test reads
  // alongside: the candidates in adjacent cells of a row are one contiguous range.
  bin_by_cell(c, g, bins_);
  const std::vector<double>& wx = bins_.wx;
  const std::vector<std::int32_t>&cell = bins_.cell, &cell_start = bins_.start;
  cell_fill_.assign(cell_start.begin(), cell_start.end() - 1);
  // The spare entries (read by the last vector of a range, never taken): finite values.
  for (std::vector<double>* v : {&sx_, &sy_, &sa_, &sr_, &sj_}) v->assign(n + kScanLanes, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t at = std::size_t(cell_fill_[std::size_t(cell[k])]++);
    sx_[at] = c.x[k], sy_[at] = c.y[k], sa_[at] = c.A[k], sr_[at] = c.R[k], sj_[at] = double(k);
  }
  const CellSorted sorted{sx_.data(), sy_.data(), sa_.data(), sr_.data(), sj_.data()};
  const ImageFrame frame(c.box);
  const double shear = c.box.gamma * L;
  PairDecider decider(c, skin_, first_, second_);
  // The columns of the rows around x: c_lo .. c_lo + ncols - 1 modulo nc, as the first column of
  // a run (in [0, nc)) and its length. The same for every row but those across the box's edge in
  // y, where x moves by the shear.
  struct Columns {
    int first, count;
  };
  const auto columns = [&](double xs) {
    const int c_lo = int(std::floor((xs - rc_) / cw));
    const int c_hi = int(std::floor((xs + rc_) / cw));
    int col0 = c_lo;  // within a box of [0, nc) for wrapped positions: no division
    if (col0 < 0)
      col0 += nc;
    else if (col0 >= nc)
      col0 -= nc;
    if (col0 < 0 || col0 >= nc) col0 = (col0 % nc + nc) % nc;
    return Columns{col0, std::max(0, std::min(nc, c_hi - c_lo + 1))};
  };
  for (std::size_t i = 0; i < n; ++i) {
    const int row_i = cell[i] / nc;
    const Columns inside = columns(wx[i]);
    for (int dr = -1; dr <= 1; ++dr) {
      int row = row_i + dr;
      Columns cols = inside;
      if (row < 0)
        row += nc, cols = columns(wx[i] + shear);  // images one box down sit at x - gamma L
      else if (row >= nc)
        row -= nc, cols = columns(wx[i] - shear);  // images one box up sit at x + gamma L
      // One run of cells, or two across the edge in x.
      const std::int32_t* start = cell_start.data() + std::size_t(row) * std::size_t(nc);
      scan_candidates(c, frame, skin_, sorted, i, std::size_t(start[cols.first]),
                      std::size_t(start[std::min(nc, cols.first + cols.count)]), decider);
      if (cols.first + cols.count > nc)
        scan_candidates(c, frame, skin_, sorted, i, std::size_t(start[0]),
                        std::size_t(start[cols.first + cols.count - nc]), decider);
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
