#include "io/value_mapping.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "core/error.h"

namespace svx {
namespace {

template <typename T>
std::vector<uint16_t> map(const ValueMapping& m, const std::vector<T>& values) {
  std::vector<std::byte> bytes(values.size() * sizeof(T));
  std::memcpy(bytes.data(), values.data(), bytes.size());
  std::vector<uint16_t> samples(values.size(), 0xdead);
  map_to_samples(m, bytes, samples);
  return samples;
}

TEST(ValueMapping, U8IsAnEightBitIdentity) {
  const ValueMapping m = ValueMapping::for_type(VoxelType::kU8, std::nullopt);
  EXPECT_EQ(m.value_bits, 8);
  EXPECT_EQ(m.max_sample(), 255);
  EXPECT_EQ(map<uint8_t>(m, {0, 1, 128, 254, 255}), (std::vector<uint16_t>{0, 1, 128, 254, 255}));
  EXPECT_DOUBLE_EQ(m.to_source(200), 200.0);
}

TEST(ValueMapping, U16IsASixteenBitIdentity) {
  const ValueMapping m = ValueMapping::for_type(VoxelType::kU16, std::nullopt);
  EXPECT_EQ(m.value_bits, 16);
  EXPECT_EQ(map<uint16_t>(m, {0, 1, 255, 256, 32768, 65534, 65535}),
            (std::vector<uint16_t>{0, 1, 255, 256, 32768, 65534, 65535}));
}

TEST(ValueMapping, I16IsShiftedBy32768AndRecordsTheOffset) {
  const ValueMapping m = ValueMapping::for_type(VoxelType::kI16, std::nullopt);
  EXPECT_EQ(m.value_bits, 16);
  EXPECT_DOUBLE_EQ(m.offset, -32768.0);
  EXPECT_DOUBLE_EQ(m.scale, 1.0);
  const std::vector<int16_t> values{-32768, -32767, -1024, -1, 0, 1, 1000, 32767};
  const std::vector<uint16_t> samples = map<int16_t>(m, values);
  EXPECT_EQ(samples, (std::vector<uint16_t>{0, 1, 31744, 32767, 32768, 32769, 33768, 65535}));
  for (std::size_t i = 0; i < values.size(); ++i) {
    EXPECT_DOUBLE_EQ(m.to_source(samples[i]), values[i]);  // source = offset + scale * sample
  }
}

// Labels are identifiers: every integer type stores them exactly, i16 as its two's-complement
// bit pattern, so label 0 (background) is sample 0 and −1 survives as 65535 ↔ −1.
TEST(ValueMapping, LabelsKeepTheirValues) {
  const ValueMapping i16 = ValueMapping::for_kind(VoxelType::kI16, ValueKind::kLabel);
  EXPECT_TRUE(i16.signed_labels);
  EXPECT_EQ(i16.value_bits, 16);
  EXPECT_DOUBLE_EQ(i16.offset, 0.0);
  const std::vector<int16_t> labels{0, 1, 2, 700, 32767, -1, -2, -32768};
  const std::vector<uint16_t> samples = map<int16_t>(i16, labels);
  EXPECT_EQ(samples, (std::vector<uint16_t>{0, 1, 2, 700, 32767, 65535, 65534, 32768}));
  for (std::size_t i = 0; i < labels.size(); ++i)
    EXPECT_DOUBLE_EQ(i16.to_source(samples[i]), labels[i]);

  const ValueMapping u16 = ValueMapping::for_kind(VoxelType::kU16, ValueKind::kLabel);
  EXPECT_FALSE(u16.signed_labels);
  EXPECT_EQ(map<uint16_t>(u16, {0, 1001, 40170, 65535}),
            (std::vector<uint16_t>{0, 1001, 40170, 65535}));
  const ValueMapping u8 = ValueMapping::for_kind(VoxelType::kU8, ValueKind::kLabel);
  EXPECT_EQ(u8.value_bits, 8);
  EXPECT_EQ(map<uint8_t>(u8, {0, 7, 255}), (std::vector<uint16_t>{0, 7, 255}));

  // Intensities are unchanged: i16 stays offset (order-preserving ramps).
  const ValueMapping intensity = ValueMapping::for_kind(VoxelType::kI16, ValueKind::kIntensity);
  EXPECT_FALSE(intensity.signed_labels);
  EXPECT_EQ(map<int16_t>(intensity, {-1, 0}), (std::vector<uint16_t>{32767, 32768}));
}

TEST(ValueMapping, F32NeedsAValidRange) {
  EXPECT_THROW(ValueMapping::for_type(VoxelType::kF32, std::nullopt), InputError);
  try {
    ValueMapping::for_type(VoxelType::kF32, std::nullopt);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("range"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ValueMapping::for_type(VoxelType::kF32, std::pair{1.0f, 1.0f}), InputError);
  EXPECT_THROW(ValueMapping::for_type(VoxelType::kF32, std::pair{2.0f, 1.0f}), InputError);
  EXPECT_THROW(ValueMapping::for_type(VoxelType::kF32,
                                      std::pair{0.0f, std::numeric_limits<float>::infinity()}),
               InputError);
  EXPECT_THROW(ValueMapping::for_type(VoxelType::kF32, std::pair{0.0f, 1.0f}, 12), InputError);
}

TEST(ValueMapping, F32MapsTheRangeOntoSixteenBits) {
  const ValueMapping m = ValueMapping::for_type(VoxelType::kF32, std::pair{-1000.0f, 3000.0f});
  EXPECT_EQ(m.value_bits, 16);
  EXPECT_DOUBLE_EQ(m.offset, -1000.0);
  EXPECT_DOUBLE_EQ(m.scale, 4000.0 / 65535.0);
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float denormal = std::numeric_limits<float>::denorm_min();
  const std::vector<float> values{-1000.0f, 3000.0f, 1000.0f, 0.0f,     -5000.0f, 1e30f,
                                  nan,      inf,     -inf,    denormal, -denormal};
  const std::vector<uint16_t> samples = map<float>(m, values);
  auto formula = [](double v) {  // round((v - lo) / (hi - lo) * 65535), v inside the range
    return static_cast<uint16_t>(std::lround((v + 1000.0) / 4000.0 * 65535.0));
  };
  EXPECT_EQ(samples[0], 0);
  EXPECT_EQ(samples[1], 65535);
  EXPECT_EQ(samples[2], formula(1000.0));  // 32767.5 -> 32768 (ties round up)
  EXPECT_EQ(samples[3], formula(0.0));     // 16383.75 -> 16384
  EXPECT_EQ(samples[4], 0);                // below the range clamps
  EXPECT_EQ(samples[5], 65535);            // above the range clamps
  EXPECT_EQ(samples[6], 0);                // NaN
  EXPECT_EQ(samples[7], 65535);            // +Inf
  EXPECT_EQ(samples[8], 0);                // -Inf
  EXPECT_EQ(samples[9], formula(0.0));     // denormals are ordinary tiny numbers
  EXPECT_EQ(samples[10], formula(0.0));
  EXPECT_NEAR(m.to_source(samples[3]), 0.0, m.scale);
}

TEST(ValueMapping, F32OntoEightBitsAndDenormalsAtTheLowEnd) {
  const ValueMapping m = ValueMapping::for_type(VoxelType::kF32, std::pair{0.0f, 1.0f}, 8);
  EXPECT_EQ(m.value_bits, 8);
  EXPECT_EQ(m.max_sample(), 255);
  const float denormal = std::numeric_limits<float>::denorm_min();
  EXPECT_EQ(map<float>(m, {0.0f, 1.0f, 0.5f, 0.25f, 0.1f, denormal, -denormal, 2.0f, -0.0f,
                           std::numeric_limits<float>::quiet_NaN()}),
            (std::vector<uint16_t>{0, 255, 128, 64, 26, 0, 0, 255, 0, 0}));
}

TEST(ValueMapping, SizeMismatchIsRejected) {
  const ValueMapping m = ValueMapping::for_type(VoxelType::kU16, std::nullopt);
  std::vector<std::byte> bytes(5);
  std::vector<uint16_t> samples(3);
  EXPECT_THROW(map_to_samples(m, bytes, samples), std::invalid_argument);
}

TEST(ValueMapping, LargeBufferMatchesScalarFormula) {
  // Exercise the vectorised loop over many lengths (remainders of the unrolled loop).
  const ValueMapping m = ValueMapping::for_type(VoxelType::kF32, std::pair{-2.0f, 2.0f});
  for (std::size_t n : {1u, 3u, 7u, 16u, 33u, 1001u}) {
    std::vector<float> values(n);
    for (std::size_t i = 0; i < n; ++i)
      values[i] = -2.5f + 5.0f * static_cast<float>(i) / static_cast<float>(n);
    const std::vector<uint16_t> samples = map<float>(m, values);
    for (std::size_t i = 0; i < n; ++i) {
      const double t = std::clamp((values[i] + 2.0) / 4.0 * 65535.0, 0.0, 65535.0);
      EXPECT_NEAR(samples[i], std::floor(t + 0.5), 0.0) << i;
    }
  }
}

}  // namespace
}  // namespace svx
