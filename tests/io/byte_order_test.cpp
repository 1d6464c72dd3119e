#include "io/byte_order.h"

#include <gtest/gtest.h>

#include <array>
#include <bit>

namespace svx {
namespace {

TEST(ByteOrder, HostOrderMatchesStdEndian) {
  const uint32_t probe = 0x01020304;
  std::array<unsigned char, 4> bytes{};
  std::memcpy(bytes.data(), &probe, 4);
  EXPECT_EQ(host_byte_order(), bytes[0] == 0x04 ? ByteOrder::kLittle : ByteOrder::kBig);
}

TEST(ByteOrder, SwapsTwoAndFourByteElements) {
  std::array<std::byte, 6> two{std::byte{1}, std::byte{2}, std::byte{3},
                               std::byte{4}, std::byte{5}, std::byte{6}};
  swap_bytes_in_place(two, 2);
  EXPECT_EQ(two, (std::array<std::byte, 6>{std::byte{2}, std::byte{1}, std::byte{4}, std::byte{3},
                                           std::byte{6}, std::byte{5}}));
  std::array<std::byte, 8> four{std::byte{1}, std::byte{2}, std::byte{3}, std::byte{4},
                                std::byte{5}, std::byte{6}, std::byte{7}, std::byte{8}};
  swap_bytes_in_place(four, 4);
  EXPECT_EQ(four,
            (std::array<std::byte, 8>{std::byte{4}, std::byte{3}, std::byte{2}, std::byte{1},
                                      std::byte{8}, std::byte{7}, std::byte{6}, std::byte{5}}));
  std::array<std::byte, 3> one{std::byte{1}, std::byte{2}, std::byte{3}};
  swap_bytes_in_place(one, 1);
  EXPECT_EQ(one, (std::array<std::byte, 3>{std::byte{1}, std::byte{2}, std::byte{3}}));
}

TEST(ByteOrder, ToHostOrderSwapsOnlyForeignOrder) {
  const uint16_t value = 0xABCD;
  std::array<std::byte, 2> bytes{};
  std::memcpy(bytes.data(), &value, 2);
  to_host_order(bytes, 2, host_byte_order());
  uint16_t same;
  std::memcpy(&same, bytes.data(), 2);
  EXPECT_EQ(same, 0xABCD);
  const ByteOrder foreign =
      host_byte_order() == ByteOrder::kLittle ? ByteOrder::kBig : ByteOrder::kLittle;
  to_host_order(bytes, 2, foreign);
  uint16_t swapped;
  std::memcpy(&swapped, bytes.data(), 2);
  EXPECT_EQ(swapped, 0xCDAB);
}

TEST(ByteOrder, RejectsBadElementSizes) {
  std::array<std::byte, 6> data{};
  EXPECT_THROW(swap_bytes_in_place(data, 3), std::invalid_argument);
  EXPECT_THROW(swap_bytes_in_place(data, 4), std::invalid_argument);  // 6 % 4 != 0
}

}  // namespace
}  // namespace svx
