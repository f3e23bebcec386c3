#pragma once
// Verlet list of pairs whose spines are within d_ij + skin, built through a cell list that is
// correct under Lees-Edwards shear at any strain (the row across the boundary is searched around
// x - gamma L). The pair's image is not stored: forces take the nearest image at every stage.
//
// Rebuild criterion. Between builds each particle moves by its non-affine displacement delta_i
// (the part of the motion that is not the host flow) and turns its spine; the spine-spine distance
// of a pair then changes by at most
//   (m_i + m_j)(1 + |dgamma|) + |dgamma| r_c,   m_i = |delta_i| + A_i |u_i - u_i(build)|,
// where dgamma is the strain since the build and r_c = 2 (A + R)_max + skin bounds |dy| of any pair
// that can touch (the host flow shears a pair by dgamma times its dy). The list stays valid while
// that bound is below the skin; the mean flow alone never triggers a rebuild.
#include <cmath>
#include <cstdint>
#include <vector>

#include "sphero/geometry/configuration.hpp"

namespace sphero {

class NeighborList {
 public:
  // What the list was built from: enough to rebuild the identical list after a restart.
  struct Reference {
    std::vector<double> x, y, ux, uy;
    double L = 0, gamma = 0;
    double strain = 0;     // total strain at the build
    long long builds = 0;  // number of builds so far (provenance, rebuild statistics)
  };

  explicit NeighborList(double skin = 0.3) : skin_(skin) {}

  double skin() const { return skin_; }
  // Builds from configuration c at total strain `strain`.
  void build(const Configuration& c, double strain);
  // Rebuilds the exact list from a saved reference (R, A taken from c).
  void restore(const Configuration& c, const Reference& ref);
  // True when the bound above reaches the skin. dnx, dny: non-affine displacement since build.
  bool needs_rebuild(const Configuration& c, const std::vector<double>& dnx,
                     const std::vector<double>& dny, double strain) const;

  std::size_t size() const { return first_.size(); }
  const std::vector<std::int32_t>& first() const { return first_; }
  const std::vector<std::int32_t>& second() const { return second_; }
  const Reference& reference() const { return ref_; }
  long long builds() const { return ref_.builds; }
  double interaction_range() const { return rc_; }

  // The cell grid the list bins particles in: cells x cells cells of side L / cells >= the
  // centre-centre range rc (fewer than 3 per side: the list tests all pairs instead).
  struct Grid {
    int cells = 0;
    double rc = 0;
  };
  static Grid grid(const Configuration& c, double skin);

  // The particles of c on grid g (at least 3 cells a side) binned by cell: each position wrapped
  // into the box (a non-finite one taken as the origin: the integrator reports it before a
  // build), its cell (row-major: rows of cells along x) and, for a stable counting sort by cell,
  // where each cell's particles start: [start[k], start[k + 1]) for cell k.
  struct CellBins {
    std::vector<double> wx, wy;
    std::vector<std::int32_t> cell, start;
  };
  static void bin_by_cell(const Configuration& c, const Grid& g, CellBins& out);

  // Whether the bound above reaches the skin, given the two largest per-particle motions m1 >= m2
  // (the integrator computes them inside its own loops) at total strain `strain`.
  bool bound_reached(double m1, double m2, double strain) const {
    const double dg = std::abs(strain - ref_.strain);
    return !((m1 + m2) * (1.0 + dg) + dg * rc_ < skin_);
  }

  // Smallest L the nearest-image rule allows: twice the longest centre-centre interaction range.
  static double min_box_length(double max_reach, double skin) {
    return 2.0 * (2.0 * max_reach + skin);
  }

 private:
  void build_pairs(const Configuration& c);

  double skin_;
  double rc_ = 0;  // centre-centre range: 2 (A + R)_max + skin
  Reference ref_;
  std::vector<std::int32_t> first_, second_;
  // Cell-list workspace, kept to avoid reallocation.
  CellBins bins_;
  std::vector<std::int32_t> cell_fill_;
  std::vector<double> sx_, sy_, sa_, sr_, sj_;
  mutable std::vector<double> motion_;
};

// The two largest of m[0..n) (m1 >= m2; 0 where n < 2). NaN counts as infinite. Branch-free over
// lanes, so it vectorises; the result is exact (a maximum does not round).
struct TopTwo {
  double m1 = 0, m2 = 0;
};
TopTwo top_two(const double* m, std::size_t n);
// The two largest of the union of two sets, from the two largest of each (for values >= 0, as
// motions are): top_two of a range in parts, exactly.
inline TopTwo merge(const TopTwo& a, const TopTwo& b) {
  TopTwo t;
  t.m1 = a.m1 < b.m1 ? b.m1 : a.m1;
  const double lo = a.m1 < b.m1 ? a.m1 : b.m1, next = a.m2 < b.m2 ? b.m2 : a.m2;
  t.m2 = lo < next ? next : lo;
  return t;
}

// All pairs with spine distance < d_ij + skin by brute force (tests and tiny systems).
void brute_force_pairs(const Configuration& c, double skin, std::vector<std::int32_t>& first,
                       std::vector<std::int32_t>& second);

}  // namespace sphero
