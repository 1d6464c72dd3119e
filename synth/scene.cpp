#include "synth/scene.h"

#include <fmt/format.h>

#include <climits>
#include <cmath>

#include "core/error.h"
#include "synth/noise.h"

namespace svx::synth {

double Scene::value_at(Vec3 p) const {
  if (!smooth()) {
    const int index = shape_index_at(p);
    return index < 0 ? background_at(p) : shape_value(shapes[static_cast<std::size_t>(index)], p);
  }
  double value = background_at(p);
  for (const SceneShape& s : shapes) {
    const double coverage = smooth_coverage(signed_distance(s.shape, p), smooth_width);
    if (coverage > 0.0) value = blend(value, shape_value(s, p), coverage);
  }
  return value;
}

bool Scene::has_gradients() const {
  if (background_gradient != Vec3{}) return true;
  for (const SceneShape& s : shapes) {
    if (s.gradient != Vec3{}) return true;
  }
  return false;
}

uint16_t Scene::voxel(int64_t i, int64_t j, int64_t k) const {
  double value = value_at(sample_point(i, j, k));
  if (noisy()) value += noise_sigma * gaussian_noise(seed, i, j, k);
  return quantize(value, max_value());
}

int Scene::shape_index_at(Vec3 p) const {
  for (std::size_t n = shapes.size(); n-- > 0;) {
    if (contains(shapes[n].shape, p)) return static_cast<int>(n);
  }
  return -1;
}

uint16_t Scene::max_value() const {
  return type == VoxelType::kU16 ? 65535 : 255;
}

std::optional<SceneProblem> Scene::check() const {
  auto volume_problem = [](std::string key, std::string what) {
    return SceneProblem{-1, key, "'" + key + "' " + what};
  };
  if (dims.x < 1 || dims.y < 1 || dims.z < 1) {
    return volume_problem("dims", "must be three positive integers");
  }
  // Rows are indexed with int64 and every voxel count must fit too.
  if (dims.x > INT64_MAX / dims.y || dims.x * dims.y > INT64_MAX / dims.z) {
    return volume_problem("dims", "describe more voxels than a 64-bit count holds");
  }
  if (type != VoxelType::kU8 && type != VoxelType::kU16) {
    return volume_problem("type", "must be \"u8\" or \"u16\"");
  }
  if (kind != ValueKind::kLabel && kind != ValueKind::kIntensity) {
    return volume_problem("kind", "must be \"label\" or \"intensity\"");
  }
  const bool labels = kind == ValueKind::kLabel;
  const uint16_t max = max_value();
  // Labels are identities, so they must be exact integers; intensities may be fractional
  // (they are rounded after smoothing and noise).
  auto value_problem = [&](double v) -> std::optional<std::string> {
    if (!std::isfinite(v) || v < 0.0 || v > max) {
      return fmt::format("must be a number in [0, {}] for {} data", max, voxel_type_name(type));
    }
    if (labels && v != std::floor(v)) return std::string{"must be an integer for label data"};
    return std::nullopt;
  };
  if (auto what = value_problem(background)) return volume_problem("background", *what);
  if (!std::isfinite(smooth_width) || smooth_width < 0.0) {
    return volume_problem("smooth_width", "must be a non-negative number");
  }
  if (!std::isfinite(noise_sigma) || noise_sigma < 0.0) {
    return volume_problem("noise_sigma", "must be a non-negative number");
  }
  const auto finite = [](Vec3 v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
  };
  if (!finite(spacing) || !(spacing.x > 0.0) || !(spacing.y > 0.0) || !(spacing.z > 0.0)) {
    return volume_problem("spacing", "must be three positive numbers");
  }
  if (!finite(background_gradient)) {
    return volume_problem("background_gradient", "must be three finite numbers");
  }
  if (labels && background_gradient != Vec3{}) {
    return volume_problem("background_gradient", "applies to intensity scenes only");
  }
  // Smoothing or noise would invent labels that exist nowhere in the scene.
  if (labels && smooth_width != 0.0) {
    return volume_problem("smooth_width", "applies to intensity scenes only (must be 0 here)");
  }
  if (labels && noise_sigma != 0.0) {
    return volume_problem("noise_sigma", "applies to intensity scenes only (must be 0 here)");
  }
  // TOML integers are signed 64-bit; a larger seed could not be written to the scene file.
  if (seed > static_cast<uint64_t>(INT64_MAX)) {
    return volume_problem("seed", "must be in [0, 2^63-1]");
  }
  if (shapes.size() > static_cast<std::size_t>(INT_MAX)) {
    return volume_problem("shape", "too many shapes");
  }
  for (std::size_t n = 0; n < shapes.size(); ++n) {
    const int index = static_cast<int>(n);
    if (auto problem = check_shape(shapes[n].shape)) {
      return SceneProblem{index, problem->key, problem->message};
    }
    if (auto what = value_problem(shapes[n].value)) {
      return SceneProblem{index, "value", "'value' " + *what};
    }
    if (!finite(shapes[n].gradient)) {
      return SceneProblem{index, "gradient", "'gradient' must be three finite numbers"};
    }
    if (labels && shapes[n].gradient != Vec3{}) {
      return SceneProblem{index, "gradient", "'gradient' applies to intensity scenes only"};
    }
  }
  return std::nullopt;
}

void Scene::validate(const std::string& source) const {
  const auto problem = check();
  if (!problem) return;
  const std::string where =
      problem->shape < 0 ? "[volume]" : fmt::format("shape {}", problem->shape + 1);
  throw InputError(describe(source, fmt::format("{}: {}", where, problem->message)));
}

}  // namespace svx::synth
