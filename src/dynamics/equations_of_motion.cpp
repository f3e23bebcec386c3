#include "sphero/dynamics/equations_of_motion.hpp"

namespace sphero {

Mobility Mobility::of(const Configuration& c) {
  Mobility m;
  const std::size_t n = c.size();
  m.inv_area.resize(n), m.inv_inertia_area.resize(n), m.anisotropy.resize(n), m.kappa.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Shape s = c.shape(i);
    m.inv_area[i] = 1.0 / s.area();
    m.inv_inertia_area[i] = 1.0 / (s.inertia_sum() * s.area());
    m.anisotropy[i] = s.anisotropy();
    m.kappa[i] = 0.5 * s.area() * s.inertia_sum();
  }
  // Equal shapes give equal values: each kind's are those of its first particle.
  std::size_t first[2] = {0, 0};
  std::size_t kinds = 0;
  m.kind.resize(n);
  for (std::size_t i = 0; i < n && kinds <= 2; ++i) {
    std::size_t k = 0;
    while (k < kinds && !(c.R[i] == c.R[first[k]] && c.A[i] == c.A[first[k]])) ++k;
    if (k == kinds) {  // a new shape: a third means no kinds
      ++kinds;
      if (k < 2) first[k] = i;
    }
    if (k < 2) m.kind[i] = std::int32_t(k);
  }
  if (kinds > 2 || n == 0) {
    m.kind.clear();
    return m;
  }
  for (std::size_t k = 0; k < 2; ++k) {
    const std::size_t i = first[k < kinds ? k : 0];
    m.kinds.inv_area[k] = m.inv_area[i];
    m.kinds.inv_inertia_area[k] = m.inv_inertia_area[i];
    m.kinds.anisotropy[k] = m.anisotropy[i];
  }
  return m;
}

namespace {

// Outputs and inputs are distinct arrays (restrict: the loop vectorises).
void rates(std::size_t n, double gdot, const double* __restrict y, const double* __restrict ux,
           const double* __restrict uy, const double* __restrict fx, const double* __restrict fy,
           const double* __restrict tau, const double* __restrict inv_area,
           const double* __restrict inv_ia, const double* __restrict aniso, double* __restrict vx,
           double* __restrict vy, double* __restrict w) {
  for (std::size_t i = 0; i < n; ++i)
    rates_of(gdot, y[i], ux[i], uy[i], fx[i], fy[i], tau[i], inv_area[i], inv_ia[i], aniso[i],
             vx[i], vy[i], w[i]);
}

}  // namespace

void compute_rates(const Configuration& c, const ForceResult& f, const Mobility& m, double gdot,
                   Rates& out) {
  const std::size_t n = c.size();
  out.resize(n);
  rates(n, gdot, c.y.data(), c.ux.data(), c.uy.data(), f.fx.data(), f.fy.data(), f.tau.data(),
        m.inv_area.data(), m.inv_inertia_area.data(), m.anisotropy.data(), out.vx.data(),
        out.vy.data(), out.w.data());
}

}  // namespace sphero
