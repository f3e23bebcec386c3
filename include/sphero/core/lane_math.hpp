#pragma once
// Numerics for loops over lanes (arrays of independent pairs or particles) that the compiler
// vectorises: selects and exact tricks instead of library calls and branches, and a fused
// multiply-add with the same rounding in the scalar and the vector code of one build.
#include <cmath>
#include <cstdint>
#include <cstring>

// Inlined into the lane loops whatever the inliner's size limits: a call there stops the loop
// from vectorising.
#if defined(__GNUC__)
#define SPHERO_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define SPHERO_ALWAYS_INLINE inline
#endif

namespace sphero {

// a * b + c in one rounding where the target has FMA instructions, in two elsewhere. Written out
// (the build forbids the compiler's own contraction, -ffp-contract=off), so every path that runs
// the same expression gets the same bits: the scalar and the vectorised loops of one build alike
// (a build for another instruction set rounds differently: results are bit-reproducible within
// one build, as SPHERO_NATIVE says).
inline double fmadd(double a, double b, double c) {
#if defined(__FMA__)
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}

namespace lane {
// Round to nearest (even) without a library call, valid for |v| < 2^51: it vectorises.
inline double round_even(double v) {
  constexpr double kMagic = 6755399441055744.0;  // 1.5 * 2^52
  return (v + kMagic) - kMagic;
}
// std::clamp without the reference (a select the vectoriser takes).
inline double clamp(double v, double lo, double hi) {
  const double a = v < lo ? lo : v;
  return hi < a ? hi : a;
}
// A double's bit pattern and back (memcpy: the vectoriser takes it as a reinterpretation).
inline std::uint64_t bits_of(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}
inline double double_of(std::uint64_t b) {
  double v;
  std::memcpy(&v, &b, sizeof v);
  return v;
}
}  // namespace lane

}  // namespace sphero
