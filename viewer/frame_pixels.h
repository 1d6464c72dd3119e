#pragma once
// The viewer's screenshots: 8-bit RGB rows written as a PNG through render/image_io.h. The
// frames themselves come from the backend as 8-bit pixels composited over the scene's background
// and quantised exactly as svx-render's PNGs (render/display_pixel.h, RenderBackend::render_rgba8),
// so a screenshot read back from the window equals `svx-render`'s PNG of the same frame (the
// host reference of that rule is tests/support/host_composite.h).

#include <cstdint>
#include <filesystem>
#include <vector>

namespace svx::viewer {

// Writes width × height × 3 bytes (row 0 at the top) as an 8-bit RGB PNG. Throws IoError.
void write_rgb8_png(const std::filesystem::path& path, const std::vector<uint8_t>& rgb, int width,
                    int height);

}  // namespace svx::viewer
