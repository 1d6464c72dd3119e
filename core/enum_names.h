#pragma once
// One parser per enum (VoxelType, ValueKind and ByteOrder in core/voxel_type.h, the construction's
// in core/split_names.h, Reconstruction in db/database_header.h, render::Mode and
// render::BackendKind in render/render_names.h): each keeps one table of accepted names, the
// first of each value its canonical (printed) name, and throws InputError listing them.

#include <cstddef>
#include <string>
#include <string_view>

#include "core/error.h"

namespace svx {

template <class E>
struct EnumName {
  std::string_view name;
  E value;
};

// "WHAT TEXT: expected a, b or c" (what: the flag or key the text came from, e.g. "--kind"); a
// `what` ending in '=' (a file's key, "FILE:3:1: 'kind' =") quotes the text: WHAT "TEXT": ….
[[noreturn]] void throw_unknown_name(std::string_view what, std::string_view text,
                                     std::string_view accepted);

// The value named `text` in `names`; InputError naming `what` and `accepted` otherwise.
template <class E, std::size_t N>
E parse_enum(const EnumName<E> (&names)[N], std::string_view text, std::string_view what,
             std::string_view accepted) {
  for (const EnumName<E>& n : names)
    if (n.name == text) return n.value;
  throw_unknown_name(what, text, accepted);
}

// The first (canonical) name of `value` in `names`, or "unknown".
template <class E, std::size_t N>
std::string_view enum_name(const EnumName<E> (&names)[N], E value) {
  for (const EnumName<E>& n : names)
    if (n.value == value) return n.name;
  return "unknown";
}

}  // namespace svx
