#include "sphero/core/provenance.hpp"

#include "sphero/build_info.hpp"

namespace sphero {

std::string provenance_isa() {
  std::string s = "x86-64";
#if !defined(__x86_64__)
  s = "non-x86-64";
#endif
#ifdef __SSE4_2__
  s += " sse4.2";
#endif
#ifdef __AVX__
  s += " avx";
#endif
#ifdef __AVX2__
  s += " avx2";
#endif
#ifdef __FMA__
  s += " fma";
#endif
#ifdef __AVX512F__
  s += " avx512f";
#endif
  return s;
}

Provenance provenance() {
  return {SPHERO_GIT_VERSION, SPHERO_VERSION,     SPHERO_COMPILER,
          SPHERO_BUILD_TYPE,  SPHERO_BUILD_FLAGS, provenance_isa()};
}

}  // namespace sphero
