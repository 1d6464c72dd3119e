#pragma once
// The table of every effect-set instantiation of a backend's frame launcher (ARCHITECTURE §4:
// only the effects a scene calls for are compiled into its kernel). Launcher<E>::run is the
// frame loop specialised for effect set E; effect_launcher(effects) picks the one the scene's
// bitmask names. One table rule for both backends; C++17 for the CUDA translation unit.

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>

#include "render/effects.h"

namespace svx::render {

namespace detail {
template <template <uint32_t> class Launcher, std::size_t... I>
constexpr auto effect_table(std::index_sequence<I...>) {
  return std::array{&Launcher<uint32_t(I)>::run...};
}
}  // namespace detail

template <template <uint32_t> class Launcher>
constexpr auto effect_launcher(uint32_t effects) {
  constexpr auto table = detail::effect_table<Launcher>(std::make_index_sequence<kEffectCount>{});
  return table[effects & (kEffectCount - 1)];
}

}  // namespace svx::render
