#pragma once
// A frame pixel as a display shows it: premultiplied RGBA composited over an opaque background
// and quantised to 8 bits (clamp to [0, 1], ·255, +0.5, truncate). Host and device code (C++17):
// the PNG writer (render/image_io.cpp) and every backend's 8-bit frames
// (RenderBackend::render_rgba8: svx-render's PNGs, the viewer's host path and its CUDA–OpenGL
// interop path) all run this one function, so svx-render's files and both viewer paths are
// byte-identical.

#include <cstddef>
#include <cstdint>

#include "render/vec_math.h"

namespace svx::render {

// Four bytes aligned as one 32-bit word, so the device stores a pixel in one write.
struct alignas(4) Rgba8 {
  uint8_t r = 0, g = 0, b = 0, a = 0;
};

// x·y + z with two roundings, as the host computes it. nvcc fuses a·b + c into one fused
// multiply-add by default (a single rounding), which would move some pixels by one level; the
// explicitly rounded intrinsics are never fused. (Host code is built as ISO C++, where GCC
// does not contract either; the named product keeps other compilers' -ffp-contract=on off it.)
SVX_INLINE float mul_add_unfused(float x, float y, float z) {
#if defined(__CUDA_ARCH__)
  return __fadd_rn(__fmul_rn(x, y), z);
#else
  const float product = x * y;
  return product + z;
#endif
}

// [0, 1] → 0..255, rounding half up; outside [0, 1] clamped (std::clamp's comparisons).
SVX_INLINE uint8_t quantize_unit(float v) {
  const float c = v < 0.0f ? 0.0f : (1.0f < v ? 1.0f : v);
  return uint8_t(mul_add_unfused(c, 255.0f, 0.5f));
}

SVX_INLINE Rgba8 display_pixel(Rgba p, Float3 background) {
  const float shows_through = 1.0f - p.a;
  return {quantize_unit(mul_add_unfused(shows_through, background.x, p.r)),
          quantize_unit(mul_add_unfused(shows_through, background.y, p.g)),
          quantize_unit(mul_add_unfused(shows_through, background.z, p.b)), 255};
}

// Pixel i of a `width`-wide float frame, displayed, into an 8-bit frame of `pitch` bytes a row
// (render/render_backend.h's Rgba8Target): one 32-bit store.
SVX_INLINE void store_display_pixel(const Rgba* src, uint8_t* dst, std::size_t pitch, int width,
                                    uint64_t i, Float3 background) {
  const uint64_t y = i / uint64_t(width), x = i % uint64_t(width);
  *reinterpret_cast<Rgba8*>(dst + y * pitch + 4 * x) = display_pixel(src[i], background);
}

}  // namespace svx::render
