#pragma once
// Random numbers whose sequence is fixed by the seed on every platform: std::mt19937_64 is
// specified exactly by the standard, the conversion to doubles below is ours (the standard
// distributions are implementation-defined).
#include <cstdint>
#include <random>

namespace sphero {

class Random {
 public:
  explicit Random(std::uint64_t seed) : gen_(seed) {}
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return double(gen_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::mt19937_64 gen_;
};

}  // namespace sphero
