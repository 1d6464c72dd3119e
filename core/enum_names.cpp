#include "core/enum_names.h"

#include <fmt/format.h>

namespace svx {

void throw_unknown_name(std::string_view what, std::string_view text, std::string_view accepted) {
  // A file's key ("FILE:3:1: 'kind' ="): the value quoted, as the file spells it.
  if (what.ends_with('='))
    throw InputError(fmt::format("{} \"{}\": expected {}", what, text, accepted));
  throw InputError(fmt::format("{} {}: expected {}", what, text, accepted));
}

}  // namespace svx
