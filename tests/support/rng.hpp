#pragma once
// Test support: random numbers that are the same on every standard library. The output of
// mt19937_64 is fixed by the standard; std::uniform_real_distribution and std::normal_distribution
// are not (libstdc++, libc++ and MSVC give different sequences from the same engine), so a seeded
// test drawing from them checks a different sample on another platform. Draw into named variables
// rather than twice in one call's arguments, whose order of evaluation differs between compilers.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>

namespace sphero::test {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  bool chance(double p) { return uniform() < p; }
  std::size_t index(std::size_t n) { return static_cast<std::size_t>(g_() % n); }
  // Strain coordinate in (-1/2, 1/2].
  double gamma() { return 0.5 - uniform(); }

  // Standard normal deviate by Marsaglia's polar method: (u, v) uniform in the unit disk gives
  // two independent N(0, 1) values, u f and v f with f = sqrt(-2 ln s / s), s = u^2 + v^2; the
  // second is kept for the next call. The rejection test is exact arithmetic, so which uniforms
  // are used is the same everywhere; only the last bit of std::log may differ between C libraries.
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2 * uniform() - 1;  // exact: uniform() is a multiple of 2^-53
      v = 2 * uniform() - 1;
      s = u * u + v * v;
    } while (s >= 1 || s == 0);
    const double f = std::sqrt(-2 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }
  double normal(double mean, double sd) { return mean + sd * normal(); }

 private:
  std::mt19937_64 g_;
  double spare_ = 0;
  bool has_spare_ = false;
};

}  // namespace sphero::test
