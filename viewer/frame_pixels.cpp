#include "viewer/frame_pixels.h"

#include "render/display_pixel.h"
#include "render/image_io.h"

namespace svx::viewer {

std::vector<uint8_t> composite_rgba8(const std::vector<render::Rgba>& image,
                                     std::array<float, 3> bg) {
  // The per-pixel rule the CUDA backend runs on the device for the interop path.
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

void write_rgb8_png(const std::filesystem::path& path, const std::vector<uint8_t>& rgb, int width,
                    int height) {
  std::vector<render::Rgba8> pixels(std::size_t(width) * std::size_t(height));
  for (std::size_t i = 0; i < pixels.size(); ++i)
    pixels[i] = {rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], 255};
  render::write_png(path, pixels, width, height);
}

}  // namespace svx::viewer
