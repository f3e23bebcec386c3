#pragma once
// Stress tensor of one configuration, p = p_el + p_dis (SPEC section 2):
//   p_el  = -(1/L^2) sum_i sum_j s_ij (x) F_ij  =  (1/L^2) sum_pairs (r_i - r_j) (x) F_ij
//   p_dis = -(1/L^2) sum_i Sigma_dis_i, with kappa = Area_i I_i / 2, e = dI/I, w = dtheta/dt:
//     Sigma_dis = kappa [ (w + gdot) e sin2th     -w (1 + e cos2th) ]
//                       [ (w + gdot)(1 - e cos2th)  -w e sin2th     ]
// (rows x, y; (a (x) b)_ab = a_a b_b). p_el and p_dis are not symmetric separately; the total is
// whenever the torques balance, since tau_i = Sigma_i,xy - Sigma_i,yx.
#include "sphero/dynamics/equations_of_motion.hpp"

namespace sphero {

struct Tensor2 {
  double xx = 0, xy = 0, yx = 0, yy = 0;
  Tensor2 operator+(const Tensor2& o) const { return {xx + o.xx, xy + o.xy, yx + o.yx, yy + o.yy}; }
};

struct StressSample {
  Tensor2 el, dis;
  Tensor2 total() const { return el + dis; }
};

// ForceResult must carry the extras (the virial); rates are those of the same configuration.
StressSample sample_stress(const Configuration& c, const ForceResult& f, const Rates& r,
                           const Mobility& m, double gdot);

// Rheology from an averaged tensor (its symmetric part):
//   p = (pxx + pyy)/2, sigma_xy = -pxy, N1 = pyy - pxx, sigma = sqrt(N1^2/4 + pxy^2),
//   theta_minus = atan2(2 sigma_xy, N1)/2 modulo 180 deg, mu = sigma/p, eta = sigma/gdot,
//   eta_p = p/gdot, J = gdot/p. mu and J are NaN at p = 0.
struct Rheology {
  double p, sigma_xy, N1, sigma, theta_minus_deg, mu, eta, eta_p, J;
};
Rheology rheology(const Tensor2& mean_total, double gdot);

// Principal stresses of the symmetric part, p_plus >= p_minus (= p +- sigma), and the direction of
// the minimal axis e_minus as an angle from the flow direction in [0, 180) degrees, by Eigen's
// self-adjoint eigen-solver: an independent route to sigma and theta_minus.
struct PrincipalStress {
  double p_plus, p_minus, minor_axis_deg;
};
PrincipalStress principal_stress(const Tensor2& t);

}  // namespace sphero
