// The CUDA backend: the brick pool in device memory (one allocation per array, slot-major),
// the cut index and the transfer table uploaded per frame (the table only when it changes),
// one launch per frame of the kernel specialised for the scene's effect set, the image copied
// back — or, for render_rgba8, composited and quantised on the device into the caller's 8-bit
// buffer (render/display_pixel.h, the host path's rule) by a second launch, so the float frame
// stays on the device. The per-ray code is render/ray_caster.h, the same the CPU backend runs.

#include <cuda_runtime.h>

#include <string>
#include <utility>

#include "render/brick_pool.h"
#include "render/cuda/cuda_parallel_for.cuh"
#include "render/cuda/device_buffer.cuh"
#include "render/display_pixel.h"
#include "render/effect_dispatch.h"
#include "render/ray_caster.h"
#include "render/render_backend.h"

namespace svx::render {
namespace {

using cuda::check;
using cuda::DeviceBuffer;

template <uint32_t E>
struct CudaFrame {
  static void run(const FrameView& view, KernelTimer& timer) {
    cuda::parallel_for(
        "trace_rays", work_items(view.camera.width, view.camera.height),
        [view] __device__(uint64_t i) { render_item<E>(view, i); }, &timer);
  }
};

class CudaBackend final : public RenderBackend {
 public:
  CudaBackend() {
    int count = 0;
    const cudaError_t err = cudaGetDeviceCount(&count);
    if (err != cudaSuccess || count == 0)
      throw DeviceError(std::string("no CUDA device available (") +
                        (err != cudaSuccess ? cudaGetErrorString(err) : "device count is 0") +
                        "); use --backend cpu");
    check(cudaSetDevice(0), "cudaSetDevice");
    cudaDeviceProp prop{};
    check(cudaGetDeviceProperties(&prop, 0), "cudaGetDeviceProperties");
    description_ = std::string(prop.name) + ", " + std::to_string(prop.totalGlobalMem >> 20) +
                   " MiB, sm_" + std::to_string(prop.major) + std::to_string(prop.minor);
  }
  std::string name() const override { return "cuda"; }
  std::string device_description() const override { return description_; }
  void allocate(uint32_t slots, int brick_size, bool split) override {
    pool_.allocate(slots, brick_size, split);
  }
  void upload_split(uint32_t slot, const uint32_t* codes, const uint16_t* front,
                    const uint16_t* back, const uint16_t* ranges) override {
    pool_.upload_split(slot, codes, front, back, ranges);
  }
  void upload_grid(uint32_t slot, const uint16_t* values, const uint16_t* ranges) override {
    pool_.upload_grid(slot, values, ranges);
  }
  void set_transfer(const std::vector<Rgba>& table,
                    const std::vector<uint32_t>& visible_below) override {
    tf_.resize(table.size(), "transfer table");
    tf_.upload(table.data(), table.size(), 0, "transfer table upload");
    visible_below_.resize(visible_below.size(), "transfer table (visible counts)");
    visible_below_.upload(visible_below.data(), visible_below.size(), 0,
                          "transfer table (visible counts) upload");
  }
  void render(FrameView view, const std::vector<CutNode>& nodes, uint32_t effects,
              std::vector<Rgba>& image, std::vector<RayCounters>* counters) override {
    const std::size_t pixels = trace(view, nodes, effects, counters);
    image.resize(pixels);
    check(cudaMemcpy(image.data(), image_.data(), pixels * sizeof(Rgba), cudaMemcpyDeviceToHost),
          "image download");
    download_counters(pixels, counters);
  }
  bool renders_rgba8() const override { return true; }
  void render_rgba8(FrameView view, const std::vector<CutNode>& nodes, uint32_t effects,
                    const Rgba8Target& target, std::vector<RayCounters>* counters) override {
    const int width = view.camera.width;
    if (target.pixels == nullptr || target.pitch % 4 != 0 || target.pitch < 4 * std::size_t(width))
      throw DeviceError(
          "render_rgba8: the target needs a device pointer and a pitch of a "
          "multiple of 4 bytes, at least 4 × width");
    const std::size_t pixels = trace(view, nodes, effects, counters);
    const Rgba* src = image_.data();
    uint8_t* dst = target.pixels;
    const std::size_t pitch = target.pitch;
    const Float3 background = target.background;
    cuda::parallel_for(
        "display_rgba8", pixels,
        [=] __device__(uint64_t i) {
          const uint64_t y = i / uint64_t(width), x = i % uint64_t(width);
          *reinterpret_cast<Rgba8*>(dst + y * pitch + 4 * x) = display_pixel(src[i], background);
        },
        &timer_);
    download_counters(pixels, counters);
  }
  KernelTimer& timer() override { return timer_; }

 private:
  // The ray-casting launch into image_ (and counters_); returns the pixel count.
  std::size_t trace(FrameView view, const std::vector<CutNode>& nodes, uint32_t effects,
                    std::vector<RayCounters>* counters) {
    const std::size_t pixels = std::size_t(view.camera.width) * std::size_t(view.camera.height);
    nodes_.resize(nodes.size(), "cut index");
    nodes_.upload(nodes.data(), nodes.size(), 0, "cut index upload");
    image_.resize(pixels, "image");
    if (counters != nullptr) counters_.resize(pixels, "ray counters");
    view = bind_frame(view, nodes_.data(), nodes.size(), pool_.view(), tf_.data(),
                      visible_below_.data(), tf_.size(), image_.data(),
                      counters != nullptr ? counters_.data() : nullptr);
    effect_launcher<CudaFrame>(effects)(view, timer_);
    return pixels;
  }
  void download_counters(std::size_t pixels, std::vector<RayCounters>* counters) {
    if (counters == nullptr) return;
    counters->resize(pixels);
    check(cudaMemcpy(counters->data(), counters_.data(), pixels * sizeof(RayCounters),
                     cudaMemcpyDeviceToHost),
          "counter download");
  }

  std::string description_;
  BrickPool<DeviceBuffer> pool_;
  DeviceBuffer<Rgba> tf_;
  DeviceBuffer<uint32_t> visible_below_;
  DeviceBuffer<CutNode> nodes_;
  DeviceBuffer<Rgba> image_;
  DeviceBuffer<RayCounters> counters_;
  KernelTimer timer_;
};

}  // namespace

std::unique_ptr<RenderBackend> make_cuda_backend() {
  return std::make_unique<CudaBackend>();
}

}  // namespace svx::render
