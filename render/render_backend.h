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

// A frame's destination other than host memory: 8-bit RGBA composited over `background` and
// quantised by render/display_pixel.h (what viewer/frame_pixels.h makes on the host), `pitch`
// bytes a row (a multiple of 4, ≥ 4 × width), row 0 at the top, in the backend's own memory —
// for CUDA a device pointer, e.g. an OpenGL pixel buffer mapped by the viewer's interop path
// (viewer/cuda_gl_buffer.h). The float frame then never leaves the device.
struct Rgba8Target {
  uint8_t* pixels = nullptr;
  std::size_t pitch = 0;
  Float3 background;
};

class RenderBackend {
 public:
  virtual ~RenderBackend() = default;
  virtual std::string name() const = 0;
  // (Re)creates the pool: `slots` bricks of brick_size³ cells; split pools keep plane codes, F
  // and B, grid pools one value per cell and their macro cells' value ranges.
  virtual void allocate(uint32_t slots, int brick_size, bool split) = 0;
  // `ranges`: the brick's macro-cell value ranges (render/macro_ranges.h, LoadedBrick::ranges).
  virtual void upload_split(uint32_t slot, const uint32_t* codes, const uint16_t* front,
                            const uint16_t* back, const uint16_t* ranges) = 0;
  virtual void upload_grid(uint32_t slot, const uint16_t* values, const uint16_t* ranges) = 0;
  // The transfer table and its count of visible entries below each value (size + 1 entries,
  // TransferTable::visible_below()).
  virtual void set_transfer(const std::vector<Rgba>& table,
                            const std::vector<uint32_t>& visible_below) = 0;
  // Renders one frame: `view` carries camera, geometry and parameters (its pointers are filled
  // by the backend), `effects` picks the specialised kernel. image (and counters, when not
  // null) are resized to width × height and filled.
  virtual void render(FrameView view, const std::vector<CutNode>& nodes, uint32_t effects,
                      std::vector<Rgba>& image, std::vector<RayCounters>* counters) = 0;
  // Whether render_rgba8 works: only where the backend's memory is not host memory (CUDA). The
  // CPU backend's frames are already on the host, and its callers convert them there.
  virtual bool renders_rgba8() const { return false; }
  // Renders as render does but writes the frame into `target` (counters still come back to
  // the host). Throws DeviceError where renders_rgba8() is false.
  virtual void render_rgba8(FrameView /*view*/, const std::vector<CutNode>& /*nodes*/,
                            uint32_t /*effects*/, const Rgba8Target& /*target*/,
                            std::vector<RayCounters>* /*counters*/) {
    throw DeviceError("the " + name() + " backend renders into host memory only");
  }
  virtual KernelTimer& timer() = 0;
  virtual std::string device_description() const = 0;
};

std::unique_ptr<RenderBackend> make_cpu_backend();
// Throws DeviceError naming the reason when CUDA cannot run (not built, no device).
std::unique_ptr<RenderBackend> make_cuda_backend();

}  // namespace svx::render
