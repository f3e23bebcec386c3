#pragma once
// Where a result came from: code version, compiler, build flags and instruction set. Recorded in
// every result and checkpoint; bit-for-bit promises hold for one build.
#include <string>

#include "sphero/core/array_map.hpp"

namespace sphero {

struct Provenance {
  std::string code_version;  // git describe of the source tree at configure time
  std::string version;       // project version
  std::string compiler;
  std::string build_type;
  std::string build_flags;
  std::string isa;  // instruction-set extensions the build was compiled for
};

Provenance provenance();
std::string provenance_isa();

// One line naming a build: "<code_version>, <compiler>, <build_type> <build_flags>, isa <isa>".
std::string describe_build(const Provenance& p);
// Empty when a and b are the same build (every field equal); else the fields that differ,
// "code_version v1 vs v2; isa ... vs ...". The bit-for-bit promise holds only within one build.
std::string build_difference(const Provenance& a, const Provenance& b);

}  // namespace sphero
