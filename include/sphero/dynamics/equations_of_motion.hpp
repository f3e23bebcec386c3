#pragma once
// Overdamped equations of motion (forces and torques balance):
//   dr_i/dt     = gdot y_i xhat + F_i / Area_i
//   dtheta_i/dt = -gdot f(theta_i) + tau_i / (I_i Area_i),  f(theta) = (1 - e_i cos 2theta)/2,
// with e_i = dI_i / I_i; cos 2theta = ux^2 - uy^2 from the spine's unit vector.
#include <cstdint>
#include <vector>

#include "sphero/forces/force_field.hpp"
#include "sphero/geometry/configuration.hpp"

namespace sphero {

struct Mobility {
  std::vector<double> inv_area;          // 1 / Area_i
  std::vector<double> inv_inertia_area;  // 1 / (I_i Area_i)
  std::vector<double> anisotropy;        // e_i = dI_i / I_i
  std::vector<double> kappa;             // Area_i I_i / 2 (prefactor of Sigma_dis)
  // Where the particles have at most two shapes (the bidisperse set-up): each particle's shape, 0
  // or 1, and the first three values of each, the same bits as the arrays; a pass over every
  // particle then streams 4 bytes per particle instead of 24. Empty for more shapes. (32 bits:
  // with a byte GCC vectorises the passes 64 particles at a time, and they got slower.)
  struct Kinds {
    double inv_area[2] = {}, inv_inertia_area[2] = {}, anisotropy[2] = {};
  };
  std::vector<std::int32_t> kind;
  Kinds kinds;
  bool by_kind() const { return !kind.empty(); }

  static Mobility of(const Configuration& c);
};

// Spin of an isolated particle in the host flow: -gdot (1 - e cos 2theta) / 2.
inline double host_spin(double gdot, double e, double ux, double uy) {
  return -0.5 * gdot * (1.0 - e * (ux * ux - uy * uy));
}

// The rates of one particle: dr/dt = gdot y xhat + F/Area, dtheta/dt = host spin + tau/(I Area).
// compute_rates and the integrator's fused passes both run this, so their rates have the same
// bits.
inline void rates_of(double gdot, double y, double ux, double uy, double fx, double fy, double tau,
                     double inv_area, double inv_ia, double aniso, double& vx, double& vy,
                     double& w) {
  vx = gdot * y + fx * inv_area;
  vy = fy * inv_area;
  w = host_spin(gdot, aniso, ux, uy) + tau * inv_ia;
}

struct Rates {
  std::vector<double> vx, vy, w;  // dr/dt and dtheta/dt
  void resize(std::size_t n) { vx.resize(n), vy.resize(n), w.resize(n); }
};

void compute_rates(const Configuration& c, const ForceResult& f, const Mobility& m, double gdot,
                   Rates& out);

}  // namespace sphero
