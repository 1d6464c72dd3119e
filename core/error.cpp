#include "core/error.h"

#include <fmt/format.h>

#include <cstring>

namespace svx {

std::string describe(const std::string& path, const std::string& what) {
  return fmt::format("{}: {}", path, what);
}

std::string describe_at(const std::string& path, unsigned long long byte_offset,
                        const std::string& what) {
  return fmt::format("{}: at byte {}: {}", path, byte_offset, what);
}

std::string describe_errno(const std::string& path, const std::string& what, int error_number) {
  return fmt::format("{}: {}: {}", path, what, std::strerror(error_number));
}

}  // namespace svx
