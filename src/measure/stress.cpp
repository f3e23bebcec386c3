#include "sphero/measure/stress.hpp"

// GCC 12 reports a false -Wmaybe-uninitialized inside its own AVX-512 intrinsics when Eigen's
// vectorised 2x2 solver is inlined with -march=native.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <Eigen/Dense>
#pragma GCC diagnostic pop
#include <cmath>
#include <limits>

#include "sphero/geometry/shape.hpp"

namespace sphero {

StressSample sample_stress(const Configuration& c, const ForceResult& f, const Rates& r,
                           const Mobility& m, double gdot) {
  const double inv_area = 1.0 / (c.box.L * c.box.L);
  StressSample s;
  s.el = {f.wxx * inv_area, f.wxy * inv_area, f.wyx * inv_area, f.wyy * inv_area};
  Tensor2 sum;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double k = m.kappa[i], e = m.anisotropy[i], w = r.w[i];
    const double c2 = c.ux[i] * c.ux[i] - c.uy[i] * c.uy[i];
    const double s2 = 2.0 * c.ux[i] * c.uy[i];
    sum.xx += k * (w + gdot) * e * s2;
    sum.xy += -k * w * (1.0 + e * c2);
    sum.yx += k * (w + gdot) * (1.0 - e * c2);
    sum.yy += -k * w * e * s2;
  }
  s.dis = {-sum.xx * inv_area, -sum.xy * inv_area, -sum.yx * inv_area, -sum.yy * inv_area};
  return s;
}

Rheology rheology(const Tensor2& t, double gdot) {
  Rheology h;
  const double pxy = 0.5 * (t.xy + t.yx);
  h.p = 0.5 * (t.xx + t.yy);
  h.sigma_xy = -pxy;
  h.N1 = t.yy - t.xx;
  h.sigma = std::sqrt(0.25 * h.N1 * h.N1 + pxy * pxy);
  double th = 0.5 * std::atan2(2.0 * h.sigma_xy, h.N1) * 180.0 / kPi;
  if (th < 0) th += 180.0;
  h.theta_minus_deg = th;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  h.mu = h.p != 0 ? h.sigma / h.p : nan;
  h.J = h.p != 0 ? gdot / h.p : nan;
  h.eta = h.sigma / gdot;
  h.eta_p = h.p / gdot;
  return h;
}

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
PrincipalStress principal_stress(const Tensor2& t) {
  Eigen::Matrix2d m;
  const double off = 0.5 * (t.xy + t.yx);
  m << t.xx, off, off, t.yy;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(m);  // eigenvalues ascending
  const Eigen::Vector2d e = es.eigenvectors().col(0);
  double th = std::atan2(e.y(), e.x()) * 180.0 / kPi;
  while (th < 0) th += 180.0;
  while (th >= 180.0) th -= 180.0;
  return {es.eigenvalues()(1), es.eigenvalues()(0), th};
}
#pragma GCC diagnostic pop

}  // namespace sphero
