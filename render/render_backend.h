#pragma once
// Where rays run: the TBB CPU backend (the reference) or CUDA. A backend owns the brick pool
// (host or device memory), receives the per-frame cut index and transfer table, and launches
// the one per-ray function of render/ray_caster.h over every pixel. This interface is host
// code (virtual is fine here); what the rays read is the POD FrameView. C++17, so the CUDA
// translation unit can implement it.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "render/frame_view.h"
#include "render/kernel_timer.h"

namespace svx::render {

// A backend that cannot run here (built without CUDA, no device, device out of memory).
class DeviceError : public UnavailableError {
 public:
  using UnavailableError::UnavailableError;
};

enum class BackendKind { kCpu, kCuda };

// Points a frame's view at the memory it reads and writes (all in the backend's memory): the
// cut index, the brick pool, the transfer table, the image and, when not null, the counters.
inline FrameView bind_frame(FrameView view, const CutNode* nodes, std::size_t node_count,
                            BrickPoolView pool, const Rgba* tf, const uint32_t* tf_visible_below,
                            std::size_t tf_size, Rgba* image, RayCounters* counters) {
  view.nodes = nodes;
  view.node_count = uint32_t(node_count);
  view.pool = pool;
  view.tf = {tf, tf_visible_below, uint32_t(tf_size)};
  view.image = image;
  view.counters = counters;
  return view;
}

// A frame as 8-bit RGBA composited over `background` and quantised by render/display_pixel.h
// (the rule svx-render's PNGs and the viewer's window follow), `pitch` bytes a row (a
// multiple of 4, ≥ 4 × width), row 0 at the top. `host`: the pixels are in host memory (every
// backend writes those; the CUDA backend composites on the device and copies the 8-bit frame,
// a quarter of the float frame's bytes). Otherwise they are in the backend's own memory — for
// CUDA a device pointer, e.g. an OpenGL pixel buffer mapped by the viewer's interop path
// (viewer/cuda_gl_buffer.h) — and the frame never leaves the device.
struct Rgba8Target {
  uint8_t* pixels = nullptr;
  std::size_t pitch = 0;
  Float3 background;
  bool host = false;
};

// Throws DeviceError unless `target` can take a frame `width` pixels wide.
inline void check_rgba8_target(const Rgba8Target& target, int width) {
  if (target.pixels == nullptr || target.pitch % 4 != 0 || target.pitch < 4 * std::size_t(width))
    throw DeviceError(
        "render_rgba8: the target needs a pixel pointer and a pitch of a multiple of 4 bytes, at "
        "least 4 × width");
}

class RenderBackend {
 public:
  virtual ~RenderBackend() = default;
  virtual std::string name() const = 0;
  // (Re)creates the pool: `slots` bricks of brick_size³ cells; split pools keep plane codes, F
  // and B, grid pools one value per cell and their macro cells' value ranges.
  virtual void allocate(uint32_t slots, int brick_size, bool split) = 0;
  // `ranges`: the brick's macro-cell value ranges (render/macro_ranges.h, LoadedBrick::ranges).
  // Both uploads may run on several threads at once, each into its own slot; what they copy
  // is in the pool when the next frame is rendered.
  virtual void upload_split(uint32_t slot, const uint32_t* codes, const uint16_t* front,
                            const uint16_t* back, const uint16_t* ranges) = 0;
  virtual void upload_grid(uint32_t slot, const uint16_t* values, const uint16_t* ranges) = 0;
  // The transfer table and its count of visible entries below each value (size + 1 entries,
  // TransferTable::visible_below()).
  virtual void set_transfer(const std::vector<Rgba>& table,
                            const std::vector<uint32_t>& visible_below) = 0;
  // Renders one frame: `view` carries camera, geometry and parameters (its pointers are filled
  // by the backend), `effects` picks the specialised kernel. image is resized to width × height
  // and filled; totals, when not null, receives the rays' counters summed.
  virtual void render(FrameView view, const std::vector<CutNode>& nodes, uint32_t effects,
                      std::vector<Rgba>& image, RayTotals* totals) = 0;
  // Whether render_rgba8 writes into targets in the backend's own memory (target.host false):
  // only where that memory is not host memory (CUDA). Host targets work on every backend.
  virtual bool renders_rgba8() const { return false; }
  // Renders as render does but writes the 8-bit frame into `target`. Throws DeviceError for a
  // device target where renders_rgba8() is false.
  virtual void render_rgba8(FrameView view, const std::vector<CutNode>& nodes, uint32_t effects,
                            const Rgba8Target& target, RayTotals* totals) = 0;
  virtual KernelTimer& timer() = 0;
  virtual std::string device_description() const = 0;
};

std::unique_ptr<RenderBackend> make_cpu_backend();
// Throws DeviceError naming the reason when CUDA cannot run (not built, no device).
std::unique_ptr<RenderBackend> make_cuda_backend();

}  // namespace svx::render
