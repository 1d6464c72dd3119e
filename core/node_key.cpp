#include "core/node_key.h"

#include <fmt/format.h>

namespace svx {

std::string to_string(const NodeKey& key) {
  return fmt::format("{}-{}-{}-{}", key.depth, key.x, key.y, key.z);
}

}  // namespace svx
