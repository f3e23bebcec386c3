#include "sphero/io/xyz_export.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "sphero/core/error.hpp"
#include "sphero/io/atomic_file.hpp"

namespace sphero {

void write_extended_xyz(const std::string& path, const Configuration& c,
                        const std::string& comment) {
  for (const char bad : {'"', '\n', '\r'})
    if (comment.find(bad) != std::string::npos)
      throw Error("xyz file '" + path + "': the comment may not hold quotes or line breaks");
  const double L = c.box.L;
  const double r_small = c.size() ? *std::min_element(c.R.begin(), c.R.end()) : 0.0;
  std::string out;
  char b[512];
  std::snprintf(b, sizeof b, "%zu\n", c.size());
  out += b;
  std::snprintf(b, sizeof b,
                "Lattice=\"%.17g 0 0 %.17g %.17g 0 0 0 1\" Origin=\"0 %.17g -0.5\" pbc=\"T T F\" "
                "Properties=species:S:1:pos:R:3:radius:R:1:aspherical_shape:R:3:orientation:R:4",
                L, c.box.gamma * L, L, -0.5 * L);
  out += b;
  if (!comment.empty()) out += " Comment=\"" + comment + "\"";
  out += "\n";
  const double h = 1.0 / std::sqrt(2.0);
  for (std::size_t i = 0; i < c.size(); ++i) {
    const double th = c.theta[i];
    std::snprintf(b, sizeof b, "%s %.17g %.17g 0 %.17g %.17g %.17g %.17g %.17g %.17g 0 %.17g\n",
                  c.R[i] > r_small ? "big" : "small", c.x[i], c.y[i], c.R[i], c.R[i], c.R[i],
                  2 * c.A[i], -std::sin(th) * h, std::cos(th) * h, h);
    out += b;
  }
  atomic_write_file(path, out, "xyz file");
}

}  // namespace sphero
