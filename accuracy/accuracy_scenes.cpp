#include "accuracy/accuracy_scenes.h"

#include <algorithm>
#include <cmath>

namespace svx::accuracy {

synth::Scene accuracy_scene(ValueKind kind, int dims, double noise) {
  const double D = dims;
  synth::Scene s;
  s.dims = {dims, dims, dims};
  s.kind = kind;
  s.type = VoxelType::kU8;
  const bool labels = kind == ValueKind::kLabel;
  s.background = labels ? 0 : 20;
  s.noise_sigma = labels ? 0.0 : noise;
  s.seed = 7;
  const synth::Vec3 c{0.32 * D + 0.13, 0.35 * D + 0.13, 0.40 * D + 0.13};
  s.shapes.push_back({synth::Sphere{c, 0.20 * D}, labels ? 1.0 : 200.0});
  s.shapes.push_back({synth::Box{{0.58 * D + 0.37, 0.15 * D + 0.37, 0.20 * D + 0.37},
                                 {0.85 * D + 0.37, 0.45 * D + 0.37, 0.60 * D + 0.37}},
                      labels ? 3.0 : 120.0});
  const synth::Vec3 n = synth::normalized({0.3, 0.5, 1.0});
  s.shapes.push_back({synth::Slab{n, synth::dot(n, {0.60 * D, 0.78 * D, 0.70 * D}), 0.12 * D},
                      labels ? 5.0 : 80.0});
  return s;
}

render::TransferFunction guard_label_tf(const std::vector<uint64_t>& counts, float extinction) {
  render::TransferFunction tf;
  tf.kind = ValueKind::kLabel;
  uint32_t top = 0;
  for (uint32_t v = 1; v < counts.size(); ++v)
    if (counts[v] > 0) top = v;
  for (uint32_t v = 1; v <= top; ++v) {
    render::TransferFunction::Label l;
    l.value = v;
    l.extinction = extinction;
    if (counts[v] > 0) {
      // Distinct hues in the red–blue plane (golden-ratio spacing).
      const float t = float(std::fmod(0.17 + 0.6180339887 * v, 1.0));
      l.color = {0.25f + 0.75f * t, 0.0f, 1.0f - 0.75f * t};
    } else {
      l.color = {0.0f, 1.0f, 0.0f};
    }
    tf.labels.push_back(l);
  }
  return tf;
}

render::TransferFunction intensity_scene_tf() {
  render::TransferFunction tf;
  tf.kind = ValueKind::kIntensity;
  tf.points = {{0, {0, 0, 0}, 0.0f},
               {50, {0.2f, 0.4f, 1.0f}, 0.0f},
               {80, {0.2f, 0.5f, 1.0f}, 0.03f},
               {120, {0.2f, 0.9f, 0.3f}, 0.05f},
               {200, {1.0f, 0.85f, 0.7f}, 0.12f},
               {255, {1, 1, 1}, 0.12f}};
  return tf;
}

render::CameraView study_camera(render::Float3 e, int width, int height, float azimuth_degrees) {
  const render::Float3 c{0.5f * e.x, 0.5f * e.y, 0.5f * e.z};
  const float D = std::max({e.x, e.y, e.z});
  // The study's view, turned about the vertical axis through the centre by the azimuth.
  const double a = double(azimuth_degrees) * 3.14159265358979323846 / 180.0;
  const double dx = -1.25 * D, dy = -1.0 * D;
  const render::Float3 eye{c.x + float(dx * std::cos(a) - dy * std::sin(a)),
                           c.y + float(dx * std::sin(a) + dy * std::cos(a)), c.z + 0.85f * D};
  return render::make_camera(eye, c, {0, 0, 1}, 42.0f, width, height);
}

}  // namespace svx::accuracy
