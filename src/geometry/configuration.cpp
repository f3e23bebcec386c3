#include "sphero/geometry/configuration.hpp"

#include <algorithm>
#include <cmath>

namespace sphero {

void Configuration::set_angle(std::size_t i, double th) {
  theta[i] = th;
  ux[i] = std::cos(th);
  uy[i] = std::sin(th);
}

double Configuration::total_area() const {
  double a = 0;
  for (std::size_t i = 0; i < size(); ++i) a += shape(i).area();
  return a;
}

void Configuration::wrap_all() {
  for (std::size_t i = 0; i < size(); ++i) box.wrap(x[i], y[i]);
}

double Configuration::max_reach() const {
  double m = 0;
  for (std::size_t i = 0; i < size(); ++i) m = std::max(m, A[i] + R[i]);
  return m;
}
double Configuration::max_A() const {
  return A.empty() ? 0.0 : *std::max_element(A.begin(), A.end());
}
double Configuration::max_R() const {
  return R.empty() ? 0.0 : *std::max_element(R.begin(), R.end());
}

Configuration make_bidisperse(std::size_t N, double alpha, double phi, double size_ratio) {
  Configuration c;
  c.resize(N);
  for (std::size_t i = 0; i < N; ++i) {
    c.R[i] = i < N / 2 ? 0.5 : 0.5 * size_ratio;
    c.A[i] = alpha * c.R[i];
    c.x[i] = c.y[i] = 0;
    c.set_angle(i, 0.0);
  }
  c.box.L = std::sqrt(c.total_area() / phi);
  c.box.gamma = 0;
  return c;
}

}  // namespace sphero
