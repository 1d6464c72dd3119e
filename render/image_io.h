#pragma once
// Frame outputs (docs/RENDERING.md §Outputs):
//  * PNG, 8-bit RGB: the premultiplied image composited over the background colour, values
//    clamped to [0, 1] and quantised (no gamma: the transfer function's colours are written as
//    they are);
//  * float image for measurements: raw little-endian float32 RGBA, premultiplied, row 0 at the
//    top, x fastest, in FILE; a JSON header beside it in FILE.json:
//    {"format": "svx-float-image", "version": 1, "width", "height", "channels": 4,
//     "type": "float32", "byte_order": "little", "layout": "rgba-premultiplied",
//     "origin": "top-left"}.

#include <array>
#include <filesystem>
#include <vector>

#include "render/display_pixel.h"
#include "render/vec_math.h"

namespace svx::render {

// Throws IoError naming the file. The float frame is displayed over `background` first
// (render/display_pixel.h); an 8-bit frame (Renderer::render_rgba8's) is written as it is.
void write_png(const std::filesystem::path& path, const std::vector<Rgba>& image, int width,
               int height, std::array<float, 3> background);
void write_png(const std::filesystem::path& path, const std::vector<Rgba8>& pixels, int width,
               int height);
void write_float_image(const std::filesystem::path& path, const std::vector<Rgba>& image, int width,
                       int height);
// Reads what write_float_image wrote (tests, bench comparisons). Throws InputError.
std::vector<Rgba> read_float_image(const std::filesystem::path& path, int& width, int& height);

}  // namespace svx::render
