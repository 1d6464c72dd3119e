#include "viewer/frame_pixels.h"

#include "render/image_io.h"

namespace svx::viewer {

void write_rgb8_png(const std::filesystem::path& path, const std::vector<uint8_t>& rgb, int width,
                    int height) {
  std::vector<render::Rgba8> pixels(std::size_t(width) * std::size_t(height));
  for (std::size_t i = 0; i < pixels.size(); ++i)
    pixels[i] = {rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2], 255};
  render::write_png(path, pixels, width, height);
}

}  // namespace svx::viewer
