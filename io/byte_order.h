#pragma once
// Host byte order and in-place byte swapping of 2- and 4-byte elements. Readers load voxels in
// the file's order and call to_host_order() once per box, so the swap is one tight loop over a
// contiguous buffer rather than a branch per voxel.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>

#include "core/voxel_type.h"

namespace svx {

constexpr ByteOrder host_byte_order() {
  static_assert(
      std::endian::native == std::endian::little || std::endian::native == std::endian::big,
      "mixed-endian hosts are not supported");
  return std::endian::native == std::endian::little ? ByteOrder::kLittle : ByteOrder::kBig;
}

// Reverses the bytes of every `element_size`-byte element of data (1: nothing to do).
// data.size() must be a multiple of element_size.
inline void swap_bytes_in_place(std::span<std::byte> data, std::size_t element_size) {
  if (element_size != 1 && element_size != 2 && element_size != 4) {
    throw std::invalid_argument("swap_bytes_in_place: element size must be 1, 2 or 4");
  }
  if (data.size() % element_size != 0) {
    throw std::invalid_argument("swap_bytes_in_place: size is not a multiple of the element size");
  }
  std::byte* p = data.data();
  const std::size_t n = data.size() / element_size;
  // memcpy keeps this valid for unaligned buffers; compilers turn it into plain loads and bswap.
  if (element_size == 2) {
    for (std::size_t i = 0; i < n; ++i) {
      uint16_t v;
      std::memcpy(&v, p + 2 * i, 2);
      v = static_cast<uint16_t>((v >> 8) | (v << 8));
      std::memcpy(p + 2 * i, &v, 2);
    }
  } else if (element_size == 4) {
    for (std::size_t i = 0; i < n; ++i) {
      uint32_t v;
      std::memcpy(&v, p + 4 * i, 4);
      v = __builtin_bswap32(v);
      std::memcpy(p + 4 * i, &v, 4);
    }
  }
}

// Converts elements stored in `order` to host order, in place.
inline void to_host_order(std::span<std::byte> data, std::size_t element_size, ByteOrder order) {
  if (order != host_byte_order()) swap_bytes_in_place(data, element_size);
}

}  // namespace svx
