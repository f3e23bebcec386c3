#include "sphero/geometry/particle_order.hpp"

#include <algorithm>
#include <cmath>

#include "sphero/geometry/neighbor_list.hpp"

namespace sphero {

std::vector<std::int32_t> cell_order(const Configuration& c, double skin) {
  const std::size_t n = c.size();
  const NeighborList::Grid g = NeighborList::grid(c, skin);
  if (g.cells < 3) return {};
  // Counting sort by cell: stable, so the result depends only on c.
  NeighborList::CellBins bins;
  NeighborList::bin_by_cell(c, g, bins);
  std::vector<std::int32_t>& start = bins.start;
  std::vector<std::int32_t> perm(n);
  for (std::size_t i = 0; i < n; ++i)
    perm[std::size_t(start[std::size_t(bins.cell[i])]++)] = std::int32_t(i);
  return perm;
}

void gather(std::vector<double>& v, const std::vector<std::int32_t>& perm,
            std::vector<double>& scratch) {
  scratch.resize(v.size());
  for (std::size_t k = 0; k < perm.size(); ++k) scratch[k] = v[std::size_t(perm[k])];
  v.swap(scratch);
}

void gather(std::vector<std::int32_t>& v, const std::vector<std::int32_t>& perm) {
  std::vector<std::int32_t> out(v.size());
  for (std::size_t k = 0; k < perm.size(); ++k) out[k] = v[std::size_t(perm[k])];
  v.swap(out);
}

void gather(Configuration& c, const std::vector<std::int32_t>& perm) {
  std::vector<double> s;
  for (std::vector<double>* v : {&c.x, &c.y, &c.ux, &c.uy, &c.theta, &c.R, &c.A})
    gather(*v, perm, s);
}

Configuration in_user_labels(const Configuration& c, const std::vector<std::int32_t>& order) {
  Configuration u = c;
  const std::size_t n = c.size();
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = std::size_t(order[k]);
    u.x[i] = c.x[k], u.y[i] = c.y[k], u.ux[i] = c.ux[k], u.uy[i] = c.uy[k];
    u.theta[i] = c.theta[k], u.R[i] = c.R[k], u.A[i] = c.A[k];
  }
  return u;
}

std::vector<std::int32_t> identity_order(std::size_t n) {
  std::vector<std::int32_t> o(n);
  for (std::size_t k = 0; k < n; ++k) o[k] = std::int32_t(k);
  return o;
}

bool is_permutation(const std::vector<std::int32_t>& order, std::size_t n) {
  if (order.size() != n) return false;
  std::vector<char> seen(n, 0);
  for (const std::int32_t i : order) {
    if (i < 0 || std::size_t(i) >= n || seen[std::size_t(i)]) return false;
    seen[std::size_t(i)] = 1;
  }
  return true;
}

}  // namespace sphero
