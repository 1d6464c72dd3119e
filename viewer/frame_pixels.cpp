#include "viewer/frame_pixels.h"

#include <algorithm>

#include "render/image_io.h"

namespace svx::viewer {
namespace {

uint8_t to_byte(float v) {
  return uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
}

}  // namespace

std::vector<uint8_t> composite_rgba8(const std::vector<render::Rgba>& image,
                                     std::array<float, 3> bg) {
  std::vector<uint8_t> out(image.size() * 4);
  for (std::size_t i = 0; i < image.size(); ++i) {
    const render::Rgba& p = image[i];
    const float t = 1.0f - p.a;
    out[4 * i + 0] = to_byte(p.r + t * bg[0]);
    out[4 * i + 1] = to_byte(p.g + t * bg[1]);
    out[4 * i + 2] = to_byte(p.b + t * bg[2]);
    out[4 * i + 3] = 255;
  }
  return out;
}

void write_rgb8_png(const std::filesystem::path& path, const std::vector<uint8_t>& rgb, int width,
                    int height) {
  // Through the renderer's PNG writer: opaque pixels of k/255 quantise back to k exactly.
  std::vector<render::Rgba> image(std::size_t(width) * std::size_t(height));
  for (std::size_t i = 0; i < image.size(); ++i)
    image[i] = {float(rgb[3 * i]) / 255.0f, float(rgb[3 * i + 1]) / 255.0f,
                float(rgb[3 * i + 2]) / 255.0f, 1.0f};
  render::write_png(path, image, width, height, {0.0f, 0.0f, 0.0f});
}

}  // namespace svx::viewer
