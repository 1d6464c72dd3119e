#include "io/value_kind_guess.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <vector>

namespace svx {
namespace {

constexpr int kNiftiIntentLabel = 1002;
constexpr int kNiftiIntentNeuroName = 1003;

std::string lower_file_name(const std::string& path) {
  std::string name = std::filesystem::path(path).filename().string();
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return char(std::tolower(c)); });
  return name;
}

}  // namespace

ValueKindGuess guess_value_kind(const VolumeReader& reader) {
  const VolumeInfo& info = reader.info();
  if (info.type == VoxelType::kF32) {
    return {ValueKind::kIntensity, "f32 voxels (labels need an integer type)"};
  }
  if (info.nifti_intent == kNiftiIntentLabel) {
    return {ValueKind::kLabel, "NIfTI intent_code 1002 (NIFTI_INTENT_LABEL)"};
  }
  if (info.nifti_intent == kNiftiIntentNeuroName) {
    return {ValueKind::kLabel, "NIfTI intent_code 1003 (NIFTI_INTENT_NEURONAME)"};
  }
  const std::string name = lower_file_name(info.path);
  for (const char* word : {"label", "seg", "atlas", "parc", "mask"}) {
    if (name.find(word) != std::string::npos) {
      return {ValueKind::kLabel, fmt::format("the file name contains \"{}\"", word)};
    }
  }

  // Content: distinct values and piecewise constancy of a few evenly spread z-slices.
  const std::size_t bytes = voxel_type_size(info.type);
  const std::size_t slice = std::size_t(info.dims.x) * std::size_t(info.dims.y);
  const int64_t slices = std::min<int64_t>(info.dims.z, kGuessSlices);
  std::vector<std::byte> raw(slice * bytes);
  std::vector<uint8_t> seen(65536, 0);
  uint64_t distinct = 0, pairs = 0, equal = 0;
  for (int64_t i = 0; i < slices; ++i) {
    const int64_t z = slices == 1 ? info.dims.z / 2 : i * (info.dims.z - 1) / (slices - 1);
    reader.read_box(Box3{{0, 0, z}, {info.dims.x, info.dims.y, z + 1}}, raw);
    uint32_t previous = 0;
    for (std::size_t v = 0; v < slice; ++v) {
      uint32_t value = 0;
      if (bytes == 1) {
        value = std::to_integer<uint32_t>(raw[v]);
      } else {
        uint16_t u;
        std::memcpy(&u, raw.data() + 2 * v, 2);
        value = u;
      }
      if (!seen[value]) {
        seen[value] = 1;
        ++distinct;
      }
      if (v % std::size_t(info.dims.x) != 0 && (value != 0 || previous != 0)) {
        ++pairs;
        equal += value == previous ? 1 : 0;
      }
      previous = value;
    }
  }
  const uint64_t max_distinct = bytes == 1 ? 64 : 4096;
  const double equal_fraction = pairs ? double(equal) / double(pairs) : 1.0;
  const std::string measured = fmt::format(
      "{} distinct values in {} sampled z-slices, {:.1f} % of neighbouring non-background voxels "
      "equal",
      distinct, slices, 100.0 * equal_fraction);
  if (distinct <= max_distinct && equal_fraction >= 0.6) {
    return {ValueKind::kLabel, measured};
  }
  return {ValueKind::kIntensity, measured};
}

}  // namespace svx
