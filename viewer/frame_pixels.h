#pragma once
// The rendered frame as the window shows it: premultiplied RGBA composited over the scene's
// background and quantised exactly as render/image_io.cpp writes PNGs (clamp, ·255, round:
// render/display_pixel.h), so a screenshot read back from the window equals `svx-render`'s PNG
// of the same frame. The compositing is not left to the shader because a GPU's float → 8-bit
// conversion may round differently; the interop path runs the same display_pixel on the device
// (RenderBackend::render_rgba8), so its frames are byte-identical to these.

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

#include "render/vec_math.h"

namespace svx::viewer {

// width × height × 4 bytes (alpha 255), row 0 at the top.
std::vector<uint8_t> composite_rgba8(const std::vector<render::Rgba>& image,
                                     std::array<float, 3> background);

// Writes width × height × 3 bytes (row 0 at the top) as an 8-bit RGB PNG. Throws IoError.
void write_rgb8_png(const std::filesystem::path& path, const std::vector<uint8_t>& rgb, int width,
                    int height);

}  // namespace svx::viewer
