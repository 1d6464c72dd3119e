#pragma once
// The optional effects of the ray caster. A scene's effect set is a bitmask; the per-ray code
// is a template over it (render/ray_caster.h) and each backend instantiates all kEffectCount
// combinations in a dispatch table, so a disabled effect is compiled out, not branched over.
//
//   kShading   diffuse (Lambert, two-sided) shading of split cells with the plane normal, and of
//              trilinear samples with the gradient; uniform cells and nearest cells are
//              ambient-weighted (they carry no normal: paper §5);
//   kSpecular  Blinn-Phong highlight on the same normals (on top of kShading or alone);
//   kFog       depth cueing: colour fades to the fog colour as exp(−density·t);
//   kBoundary  boundary emphasis: split cells seen edge-on darken, (1 − k·(1 − |n·v|)²), a
//              silhouette line along every material interface.

#include <cstdint>

#include "render/vec_math.h"

namespace svx::render {

enum Effect : uint32_t {
  kShading = 1u << 0,
  kSpecular = 1u << 1,
  kFog = 1u << 2,
  kBoundary = 1u << 3,
};
inline constexpr uint32_t kEffectBits = 4;
inline constexpr uint32_t kEffectCount = 1u << kEffectBits;

struct Lighting {
  float ambient = 0.35f;
  float diffuse = 0.65f;
  float specular = 0.4f;
  float shininess = 32.0f;
  Float3 light_dir{0.0f, 0.0f, 0.0f};  // towards the light; (0,0,0) = headlight (−ray dir)
  float fog_density = 0.002f;          // per world unit
  Float3 fog_color{1.0f, 1.0f, 1.0f};
  float boundary_strength = 0.8f;
};

}  // namespace svx::render
