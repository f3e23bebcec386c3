#include "sphero/core/array_map.hpp"

#include "sphero/core/error.hpp"

namespace sphero {

const std::vector<double>& required(const ArrayMap& m, const std::string& key,
                                    const std::string& what) {
  const auto it = m.find(key);
  if (it == m.end()) throw Error(what + ": saved state lacks '" + key + "'");
  return it->second;
}

}  // namespace sphero
