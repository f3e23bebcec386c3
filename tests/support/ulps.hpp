#pragma once
// Distance in units in the last place between doubles, and bit-for-bit equality of two doubles
// (signed zeros told apart), for the tests of the polynomial elementary functions.
#include <cstdint>
#include <cstring>
#include <limits>

namespace sphero::test {

// The doubles in order as integers (negative ones mirrored), so that neighbours differ by 1.
inline std::int64_t ordered(double v) {
  std::int64_t i;
  std::memcpy(&i, &v, sizeof i);
  return i < 0 ? std::numeric_limits<std::int64_t>::min() - i : i;
}
inline std::int64_t ulps(double a, double b) {
  const std::int64_t d = ordered(a) - ordered(b);
  return d < 0 ? -d : d;
}
inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

}  // namespace sphero::test
