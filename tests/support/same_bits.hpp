#pragma once
// Bit-for-bit equality of arrays of doubles (NaN payloads and signed zeros included), for the
// exact-continuation and reproducibility tests.
#include <cstring>
#include <vector>

namespace sphero::test {

inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

}  // namespace sphero::test
