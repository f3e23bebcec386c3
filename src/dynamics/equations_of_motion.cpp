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
  return m;
}

void compute_rates(const Configuration& c, const ForceResult& f, const Mobility& m, double gdot,
                   Rates& out) {
  const std::size_t n = c.size();
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    out.vx[i] = gdot * c.y[i] + f.fx[i] * m.inv_area[i];
    out.vy[i] = f.fy[i] * m.inv_area[i];
    out.w[i] =
        host_spin(gdot, m.anisotropy[i], c.ux[i], c.uy[i]) + f.tau[i] * m.inv_inertia_area[i];
  }
}

}  // namespace sphero
