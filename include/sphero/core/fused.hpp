#pragma once
// a * b + c in one rounding where the target has FMA instructions, in two elsewhere. Written out
// (the build forbids the compiler's own contraction, -ffp-contract=off), so every path that runs
// the same expression gets the same bits: the scalar and the vectorised loops of one build alike
// (a build for another instruction set rounds differently: results are bit-reproducible within
// one build, as SPHERO_NATIVE says).
#include <cmath>

// Inlined into the lane loops whatever the inliner's size limits: a call there stops the loop
// from vectorising.
#if defined(__GNUC__)
#define SPHERO_ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define SPHERO_ALWAYS_INLINE inline
#endif

namespace sphero {

inline double fmadd(double a, double b, double c) {
#if defined(__FMA__)
  return std::fma(a, b, c);
#else
  return a * b + c;
#endif
}

}  // namespace sphero
