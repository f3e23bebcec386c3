// A start configuration is checked against the task options: every mismatch is refused naming
// the source and the option.
#include <gtest/gtest.h>

#include <string>

#include "random_configs.hpp"
#include "sphero/run/config_check.hpp"
#include "test_files.hpp"

namespace sphero {
namespace {

using test::error_of;

TaskParams task(long long N, double alpha, double phi, double ratio) {
  TaskParams p;
  p.N = N;
  p.alpha = alpha;
  p.phi = phi;
  p.size_ratio = ratio;
  return p;
}

TEST(ConfigCheck, MismatchWithTheOptionsIsRefusedNamingTheOption) {
  test::Rng rng(7);
  const Configuration r = test::random_configuration(64, 1, 0.8, rng);
  const std::string path = "start.txt";  // only named in the messages
  EXPECT_NO_THROW(check_configuration_matches(r, task(64, 1, 0.8, 1.4), path));
  auto refusal = [&](const Configuration& cc, const TaskParams& p) {
    return error_of([&] { check_configuration_matches(cc, p, path); });
  };
  std::string msg = refusal(r, task(32, 1, 0.8, 1.4));
  EXPECT_NE(msg.find("configuration '" + path + "'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("has 64 particles, but -N is 32"), std::string::npos) << msg;
  msg = refusal(r, task(64, 0.5, 0.8, 1.4));
  EXPECT_NE(msg.find("-alpha is 0.5"), std::string::npos) << msg;
  msg = refusal(r, task(64, 1, 0.8, 1.2));
  EXPECT_NE(msg.find("-size_ratio 1.2"), std::string::npos) << msg;
  msg = refusal(r, task(64, 1, 0.81, 1.4));
  EXPECT_NE(msg.find("differs from -phi 0.81"), std::string::npos) << msg;
  // phi to 1e-9 relative.
  EXPECT_NO_THROW(check_configuration_matches(r, task(64, 1, 0.8 * (1 + 1e-10), 1.4), path));
  EXPECT_NE(refusal(r, task(64, 1, 0.8 * (1 + 1e-8), 1.4)).find("-phi"), std::string::npos);
  // Right radii, wrong mixture.
  Configuration mix = r;
  mix.R[63] = 0.5;
  mix.A[63] = 0.5;
  msg = refusal(mix, task(64, 1, mix.packing_fraction(), 1.4));
  EXPECT_NE(msg.find("has 33 small (R = 0.5) and 31 big"), std::string::npos) << msg;
  EXPECT_NE(msg.find("-size_ratio 1.4"), std::string::npos) << msg;
  // A disk model needs A = 0 exactly.
  Configuration disks = test::random_configuration(64, 0, 0.8, rng);
  EXPECT_NO_THROW(check_configuration_matches(disks, task(64, 0, 0.8, 1.4), path));
  disks.A[5] = 1e-20;
  EXPECT_NE(refusal(disks, task(64, 0, 0.8, 1.4)).find("particle 5 has A/R"), std::string::npos);
}

}  // namespace
}  // namespace sphero
