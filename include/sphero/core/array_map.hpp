#pragma once
// Named arrays of doubles: how measurements hand their state to checkpoints and result files
// without knowing either format. Ordered by name, so every writer sees the same order.
#include <map>
#include <string>
#include <vector>

namespace sphero {

using ArrayMap = std::map<std::string, std::vector<double>>;

// The array saved under `key`; a missing one is refused naming the owner (`what`) and the key.
const std::vector<double>& required(const ArrayMap& m, const std::string& key,
                                    const std::string& what);

}  // namespace sphero
