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

}  // namespace sphero
