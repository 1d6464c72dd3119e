#include "pipeline/build_config.h"

#include <fmt/format.h>

#include "core/error.h"

namespace svx {

void BuildConfig::validate() const {
  auto fail = [](const std::string& what) { throw InputError("build configuration: " + what); };
  if (split.block_width != 2 && split.block_width != 4) {
    fail(fmt::format("block_width = {}: expected 2 or 4", split.block_width));
  }
  if (split.overlap < 0 || split.overlap > 2) {
    fail(fmt::format("overlap = {}: expected 0, 1 or 2", split.overlap));
  }
  if (inner_overlap && (*inner_overlap < 0 || *inner_overlap > 2)) {
    fail(fmt::format("inner_overlap = {}: expected 0, 1 or 2", *inner_overlap));
  }
  if (brick_size < 2 || brick_size > 256) {
    fail(fmt::format("brick_size = {}: expected 2..256", brick_size));
  }
  if (!(split.separation_threshold >= 0.0)) {
    fail(fmt::format("separation_threshold = {}: expected a number ≥ 0",
                     split.separation_threshold));
  }
  if (split.max_iterations < 1) {
    fail(fmt::format("max_iterations = {}: expected ≥ 1", split.max_iterations));
  }
  if (!(split.min_barycentre_distance >= 0.0)) {
    fail(fmt::format("min_barycentre_distance = {}: expected ≥ 0", split.min_barycentre_distance));
  }
  if (f32_bits != 8 && f32_bits != 16)
    fail(fmt::format("f32_bits = {}: expected 8 or 16", f32_bits));
  if (f32_range && !(f32_range->first < f32_range->second)) {
    fail(fmt::format("f32_range = [{}, {}]: expected low < high", f32_range->first,
                     f32_range->second));
  }
}

}  // namespace svx
