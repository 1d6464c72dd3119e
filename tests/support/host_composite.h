#pragma once
// The host reference of what the backends' 8-bit frames must be (RenderBackend::render_rgba8):
// a float frame composited over the background pixel by pixel with render/display_pixel.h, the
// rule svx-render's PNGs and the viewer's window follow. The interop tests compare the device's
// frames and the window's read-back against it.

#include <array>
#include <cstdint>
#include <vector>

#include "render/display_pixel.h"
#include "render/vec_math.h"

namespace svx::testing {

// width × height × 4 bytes (alpha 255), row 0 at the top.
inline std::vector<uint8_t> composite_rgba8(const std::vector<render::Rgba>& image,
                                            std::array<float, 3> bg) {
  const render::Float3 background{bg[0], bg[1], bg[2]};
  std::vector<uint8_t> out(image.size() * 4);
  for (std::size_t i = 0; i < image.size(); ++i) {
    const render::Rgba8 q = render::display_pixel(image[i], background);
    out[4 * i + 0] = q.r;
    out[4 * i + 1] = q.g;
    out[4 * i + 2] = q.b;
    out[4 * i + 3] = q.a;
  }
  return out;
}

}  // namespace svx::testing
