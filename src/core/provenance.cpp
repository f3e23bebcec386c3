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

std::string describe_build(const Provenance& p) {
  return p.code_version + " (version " + p.version + "), " + p.compiler + ", " + p.build_type +
         " " + p.build_flags + ", isa " + p.isa;
}

std::string build_difference(const Provenance& a, const Provenance& b) {
  std::string out;
  const auto field = [&](const char* name, const std::string& x, const std::string& y) {
    if (x == y) return;
    out += (out.empty() ? "" : "; ") + std::string(name) + " '" + x + "' vs '" + y + "'";
  };
  field("code_version", a.code_version, b.code_version);
  field("version", a.version, b.version);
  field("compiler", a.compiler, b.compiler);
  field("build_type", a.build_type, b.build_type);
  field("build_flags", a.build_flags, b.build_flags);
  field("isa", a.isa, b.isa);
  return out;
}

}  // namespace sphero
