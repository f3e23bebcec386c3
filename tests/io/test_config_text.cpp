// Text configurations: exact round trip, wrapping on load, refusal of every kind of bad line with
// its line number; the force dump against the contact law.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rng.hpp"
#include "sphero/core/error.hpp"
#include "sphero/dynamics/equations_of_motion.hpp"
#include "sphero/forces/contact.hpp"
#include "sphero/io/config_text.hpp"
#include "sphero/run/force_snapshot.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

namespace fs = std::filesystem;

class ConfigText : public test::TempDirTest {
 protected:
  std::string with_content(const std::string& text, const std::string& name = "c.txt") {
    const std::string path = file(name);
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
};

using test::error_of;

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

// A bidisperse configuration with random positions (wrapped) and unwrapped angles.
Configuration random_configuration(std::size_t n, double alpha, double phi, double gamma) {
  Configuration c = make_bidisperse(n, alpha, phi, 1.4);
  c.box.gamma = gamma;
  test::Rng rng(7);
  for (std::size_t i = 0; i < n; ++i) {
    c.x[i] = c.box.L * rng.uniform();
    c.y[i] = c.box.L * (rng.uniform() - 0.5);
    c.set_angle(i, 40 * (rng.uniform() - 0.5));
  }
  c.wrap_all();
  return c;
}

TEST_F(ConfigText, RoundTripIsExact) {
  const Configuration c = random_configuration(64, 1, 0.8, 0.3183098861837907);
  const std::string path = file("c.txt");
  write_configuration(path, c);
  EXPECT_FALSE(fs::exists(path + ".tmp"));
  const Configuration r = read_configuration(path);
  ASSERT_EQ(r.size(), c.size());
  EXPECT_TRUE(same_bits(r.box.L, c.box.L));
  EXPECT_TRUE(same_bits(r.box.gamma, c.box.gamma));
  for (std::size_t i = 0; i < c.size(); ++i) {
    EXPECT_TRUE(same_bits(r.x[i], c.x[i])) << i;
    EXPECT_TRUE(same_bits(r.y[i], c.y[i])) << i;
    EXPECT_TRUE(same_bits(r.theta[i], c.theta[i])) << i;
    EXPECT_TRUE(same_bits(r.R[i], c.R[i])) << i;
    EXPECT_TRUE(same_bits(r.A[i], c.A[i])) << i;
    EXPECT_EQ(r.ux[i], std::cos(c.theta[i]));
    EXPECT_EQ(r.uy[i], std::sin(c.theta[i]));
  }
  // Writing what was read gives the same file.
  const std::string again = file("again.txt");
  write_configuration(again, r);
  std::ifstream a(path), b(again);
  std::stringstream sa, sb;
  sa << a.rdbuf();
  sb << b.rdbuf();
  EXPECT_EQ(sa.str(), sb.str());
  EXPECT_EQ(sa.str().substr(0, 2), "# ");
  EXPECT_NE(sa.str().find("\nL "), std::string::npos);
}

TEST_F(ConfigText, PositionsInOtherImagesAreWrapped) {
  // L = 10, gamma = 0.25: one box up is shifted by +2.5 in x.
  const std::string path = with_content(
      "# made by hand\r\n"
      "\n"
      "   # indented comment\n"
      "L 10\tgamma 0.25 N 3\r\n"
      "13.0 7.0 0 0.5 0.5\n"      // one box up: y - 10, x - 2.5, then x mod 10
      "-1.0 -6.0 1 0.7 0.7\r\n"   // one box down: y + 10, x + 2.5
      "  25.5\t-2.0 2 0.5 0.5\n"  // two boxes right
      "# trailing comment\n");
  const Configuration c = read_configuration(path);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_DOUBLE_EQ(c.x[0], 0.5);
  EXPECT_DOUBLE_EQ(c.y[0], -3.0);
  EXPECT_DOUBLE_EQ(c.x[1], 1.5);
  EXPECT_DOUBLE_EQ(c.y[1], 4.0);
  EXPECT_DOUBLE_EQ(c.x[2], 5.5);
  EXPECT_DOUBLE_EQ(c.y[2], -2.0);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_GE(c.x[i], 0.0);
    EXPECT_LT(c.x[i], 10.0);
    EXPECT_GE(c.y[i], -5.0);
    EXPECT_LT(c.y[i], 5.0);
  }
  EXPECT_EQ(c.theta[1], 1.0);
  EXPECT_EQ(c.ux[1], std::cos(1.0));
  EXPECT_EQ(c.uy[1], std::sin(1.0));
  EXPECT_EQ(c.R[1], 0.7);
  // gamma = -1/2 is the same shift as +1/2, which is what the box keeps.
  EXPECT_EQ(
      read_configuration(with_content("L 10 gamma -0.5 N 1\n1 1 0 0.5 0\n", "g.txt")).box.gamma,
      0.5);
}

TEST_F(ConfigText, BadLinesAreRefusedWithTheirLineNumber) {
  const std::string head = "# comment\nL 10 gamma 0 N 2\n";
  const std::string ok = "1 2 0.5 0.5 0.5\n";
  const struct {
    std::string text, expect;
  } cases[] = {
      {"", "no header line"},
      {"# only a comment\n\n", "no header line"},
      {"L 10 gamma 0\n", "line 1: expected the header"},
      {"# c\nLx 10 gamma 0 N 2\n", "line 2: expected the header"},
      {"L 10 N 2 gamma 0\n", "line 1: expected the header"},
      {"L ten gamma 0 N 2\n", "line 1: L 'ten' is not a number"},
      {"L 0 gamma 0 N 2\n", "line 1: L = 0 must be > 0"},
      {"L -3 gamma 0 N 2\n", "line 1: L = -3 must be > 0"},
      {"L inf gamma 0 N 2\n", "line 1: L 'inf' is not finite"},
      {"L 10 gamma 0.6 N 2\n", "line 1: gamma = 0.6 must lie in [-1/2, 1/2]"},
      {"L 10 gamma nan N 2\n", "line 1: gamma 'nan' is not finite"},
      {"L 10 gamma 0 N 0\n", "line 1: N '0' must be a whole number"},
      {"L 10 gamma 0 N 2.5\n", "line 1: N '2.5' must be a whole number"},
      {"L 10 gamma 0 N -2\n", "line 1: N '-2' must be a whole number"},
      {head + ok + "1 2 0.5 0.5\n", "line 4: expected 5 numbers (x y theta R A), found 4"},
      {head + ok + "1 2 0.5 0.5 0.5 6\n", "line 4: expected 5 numbers (x y theta R A), found 6"},
      {head + "1,2,0.5,0.5,0.5\n" + ok, "line 3: expected 5 numbers (x y theta R A), found 1"},
      {head + ok + "1 2 abc 0.5 0.5\n", "line 4: theta 'abc' is not a number"},
      {head + ok + "1 2.5x 0 0.5 0.5\n", "line 4: y '2.5x' is not a number"},
      {head + ok + "nan 2 0 0.5 0.5\n", "line 4: x 'nan' is not finite"},
      {head + ok + "1 -inf 0 0.5 0.5\n", "line 4: y '-inf' is not finite"},
      {head + ok + "1 2 1e999 0.5 0.5\n", "line 4: theta '1e999' is not finite"},
      {head + ok + "1 2 0 0 0.5\n", "line 4: R = 0 must be > 0"},
      {head + ok + "1 2 0 -0.5 0.5\n", "line 4: R = -0.5 must be > 0"},
      {head + ok + "1 2 0 0.5 -0.1\n", "line 4: A = -0.1 must be >= 0"},
      {head + ok + "1 2 0 0.5 nan\n", "line 4: A 'nan' is not finite"},
      {head + ok, "the file ends (line 3) after 1 of the N = 2 particles"},
      {head + ok + ok + "\n" + ok, "line 6: more particle lines than the N = 2 of the header"},
  };
  for (const auto& t : cases) {
    const std::string path = with_content(t.text);
    const std::string msg = error_of([&] { read_configuration(path); });
    EXPECT_NE(msg.find("configuration '" + path + "'"), std::string::npos) << msg;
    EXPECT_NE(msg.find(t.expect), std::string::npos)
        << "file:\n"
        << t.text << "\nmessage: " << msg << "\nexpected: " << t.expect;
  }
  const std::string missing = file("missing.txt");
  EXPECT_NE(error_of([&] {
              read_configuration(missing);
            }).find("configuration '" + missing + "': cannot open"),
            std::string::npos);
}

TEST_F(ConfigText, WriterRefusesWhatTheReaderWouldRefuse) {
  Configuration c = random_configuration(4, 1, 0.5, 0);
  c.x[2] = std::nan("");
  const std::string path = file("c.txt");
  EXPECT_NE(error_of([&] { write_configuration(path, c); }).find("particle 2"), std::string::npos);
  EXPECT_FALSE(fs::exists(path));
  c.x[2] = 1;
  EXPECT_NE(error_of([&] { write_configuration(file("no/dir/c.txt"), c); }).find("cannot create"),
            std::string::npos);
}

// ---- force dump ----

struct Dump {
  std::vector<std::vector<double>> rows;
  std::vector<double> p_el, p_dis;
  double energy = 0;
  long long contacts = -1;
  std::string columns;
};

std::vector<double> numbers_after(const std::string& line, char sep) {
  std::istringstream in(line.substr(line.find(sep) + 1));
  std::vector<double> v;
  std::string tok;
  while (in >> tok) v.push_back(std::strtod(tok.c_str(), nullptr));
  return v;
}

Dump read_dump(const std::string& path) {
  Dump d;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("# p_el ", 0) == 0) {
      d.p_el = numbers_after(line, ':');
    } else if (line.rfind("# p_dis ", 0) == 0) {
      d.p_dis = numbers_after(line, ':');
    } else if (line.rfind("# energy ", 0) == 0) {
      std::istringstream s(line.substr(9));
      std::string word;
      s >> d.energy >> word >> d.contacts;
    } else if (line.rfind("# columns: ", 0) == 0) {
      d.columns = line.substr(11);
    } else if (!line.empty() && line[0] != '#') {
      d.rows.push_back(numbers_after(" " + line, ' '));
    }
  }
  return d;
}

Configuration two_particles(double gamma, double xi, double yi, double ti, double xj, double yj,
                            double tj) {
  Configuration c;
  c.resize(2);
  c.box.L = 10;
  c.box.gamma = gamma;
  c.x = {xi, xj};
  c.y = {yi, yj};
  c.R = {0.5, 0.7};
  c.A = {0.5, 0.7};
  c.set_angle(0, ti);
  c.set_angle(1, tj);
  return c;
}

TEST_F(ConfigText, ForceDumpOfTwoParticlesFollowsTheContactLaw) {
  const double gdot = 1e-3;
  // An interior pair, and a pair touching across the Lees-Edwards boundary (gamma L = 2 shift).
  const Configuration configs[] = {two_particles(0, 5, 0, 0, 5, 0.8, 0.3),
                                   two_particles(0.2, 5, 4.8, 0.1, 3.1, -4.2, 1.2)};
  for (const Configuration& c : configs) {
    const std::string path = file("forces.txt");
    const ForceSnapshot snap = force_snapshot(c, gdot, 0.3);
    write_force_dump(path, c, snap.forces, snap.stress, gdot, 0.3);
    const Dump d = read_dump(path);

    double dx = c.x[0] - c.x[1], dy = c.y[0] - c.y[1];
    c.box.nearest_image(dx, dy);
    Contact ct;
    ASSERT_EQ(evaluate_contact({dx, dy, c.ux[0], c.uy[0], c.ux[1], c.uy[1], c.A[0], c.A[1]}, c.R[0],
                               c.R[1], ct),
              ContactStatus::Touching);
    ASSERT_GT(std::abs(ct.fx) + std::abs(ct.fy), 0.01);

    EXPECT_EQ(d.columns, "i x y theta fx fy tau");
    ASSERT_EQ(d.rows.size(), 2u);
    for (std::size_t i = 0; i < 2; ++i) {
      ASSERT_EQ(d.rows[i].size(), 7u);
      EXPECT_EQ(d.rows[i][0], double(i));
      EXPECT_EQ(d.rows[i][1], c.x[i]);
      EXPECT_EQ(d.rows[i][2], c.y[i]);
      EXPECT_EQ(d.rows[i][3], c.theta[i]);
    }
    EXPECT_DOUBLE_EQ(d.rows[0][4], ct.fx);
    EXPECT_DOUBLE_EQ(d.rows[0][5], ct.fy);
    EXPECT_DOUBLE_EQ(d.rows[0][6], ct.torque_i);
    EXPECT_DOUBLE_EQ(d.rows[1][4], -ct.fx);
    EXPECT_DOUBLE_EQ(d.rows[1][5], -ct.fy);
    EXPECT_DOUBLE_EQ(d.rows[1][6], ct.torque_j);
    EXPECT_DOUBLE_EQ(d.energy, ct.energy);
    EXPECT_EQ(d.contacts, 1);

    // p_el = (1/L^2) (r_i - r_j) (x) F_ij.
    const double a = c.box.L * c.box.L;
    ASSERT_EQ(d.p_el.size(), 4u);
    EXPECT_DOUBLE_EQ(d.p_el[0], dx * ct.fx / a);
    EXPECT_DOUBLE_EQ(d.p_el[1], dx * ct.fy / a);
    EXPECT_DOUBLE_EQ(d.p_el[2], dy * ct.fx / a);
    EXPECT_DOUBLE_EQ(d.p_el[3], dy * ct.fy / a);

    // p_dis from the rates of these forces, by the formula of measure/stress.hpp.
    const Mobility m = Mobility::of(c);
    const double tau[2] = {ct.torque_i, ct.torque_j};
    double s[4] = {0, 0, 0, 0};
    for (std::size_t i = 0; i < 2; ++i) {
      const double w =
          host_spin(gdot, m.anisotropy[i], c.ux[i], c.uy[i]) + tau[i] * m.inv_inertia_area[i];
      const double k = m.kappa[i], e = m.anisotropy[i];
      const double c2 = std::cos(2 * c.theta[i]), s2 = std::sin(2 * c.theta[i]);
      s[0] += k * (w + gdot) * e * s2;
      s[1] += -k * w * (1 + e * c2);
      s[2] += k * (w + gdot) * (1 - e * c2);
      s[3] += -k * w * e * s2;
    }
    ASSERT_EQ(d.p_dis.size(), 4u);
    for (int k = 0; k < 4; ++k) EXPECT_NEAR(d.p_dis[k], -s[k] / a, 1e-13 * std::abs(s[k] / a)) << k;
  }
}

TEST_F(ConfigText, ForceSnapshotRefusesCrossedSpinesAndTooSmallBoxes) {
  // Two spines crossing in an X.
  const Configuration crossed = two_particles(0, 5, 0, 0.5, 5, 0, -0.5);
  std::string msg = error_of([&] { force_snapshot(crossed, 1e-3, 0.3); });
  EXPECT_NE(msg.find("the spines of particles 0 and 1 cross"), std::string::npos) << msg;
  Configuration tiny = two_particles(0, 1, 0, 0, 2, 1, 0);
  tiny.box.L = 3;
  msg = error_of([&] { force_snapshot(tiny, 1e-3, 0.3); });
  EXPECT_EQ(msg.rfind("neighbour list", 0), 0u) << msg;
}

}  // namespace
}  // namespace sphero
