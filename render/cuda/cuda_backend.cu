// The CUDA backend: the brick pool in device memory (one allocation per array, slot-major),
// the cut index and the transfer table uploaded per frame (the table only when it changes),
// one launch per frame of the kernel specialised for the scene's effect set, the image copied
// back — or, for render_rgba8, composited and quantised on the device (render/display_pixel.h,
// the host path's rule) by a second launch into the caller's 8-bit buffer, or for a host target
// into a device frame copied back at 4 bytes a pixel. The per-ray counters are summed on the
// device; only their totals are copied back. The per-ray code is render/ray_caster.h, the same the
// CPU backend runs.

#include <cuda_runtime.h>

#include <algorithm>
#include <string>
#include <thread>
#include <utility>

#include "render/brick_pool.h"
#include "render/cuda/cuda_parallel_for.cuh"
#include "render/cuda/device_buffer.cuh"
#include "render/cuda/staged_upload.cuh"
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

// Partial sums the per-ray counters are added into, spread so that the warps' atomics do not
// all meet on one address (they did: 0.43 ms a 4K frame on the H100); the host adds them up.
constexpr uint32_t kTotalsSpread = 64;

// The per-ray counters c[0, n) added to out[0, kTotalsSpread): one 64-bit atomic per warp.
void sum_counters(const RayCounters* c, uint64_t n, RayTotals* out, KernelTimer& timer) {
  // Whole warps (every lane takes part in the shuffles; those past the frame add 0).
  cuda::parallel_for(
      "sum_counters", (n + 31) / 32 * 32,
      [=] __device__(uint64_t i) {
        unsigned long long steps = i < n ? c[i].dda_steps : 0, leaves = i < n ? c[i].leaves : 0;
        for (int d = 16; d > 0; d /= 2) {
          steps += __shfl_down_sync(0xFFFFFFFFu, steps, d);
          leaves += __shfl_down_sync(0xFFFFFFFFu, leaves, d);
        }
        if ((threadIdx.x & 31u) == 0) {
          RayTotals& t = out[(i / 32) % kTotalsSpread];
          atomicAdd(reinterpret_cast<unsigned long long*>(&t.dda_steps), steps);
          atomicAdd(reinterpret_cast<unsigned long long*>(&t.leaves), leaves);
        }
      },
      &timer);
}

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
    // The renderer's uploads run on TBB's threads (one per core) and its own.
    cuda::reserve_staged_uploads(std::size_t(std::max(1u, std::thread::hardware_concurrency())) +
                                 1);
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
              std::vector<Rgba>& image, RayTotals* totals) override {
    const std::size_t pixels = trace(view, nodes, effects, totals);
    image.resize(pixels);
    check(cudaMemcpy(image.data(), image_.data(), pixels * sizeof(Rgba), cudaMemcpyDeviceToHost),
          "image download");
    download_totals(totals);
  }
  bool renders_rgba8() const override { return true; }
  void render_rgba8(FrameView view, const std::vector<CutNode>& nodes, uint32_t effects,
                    const Rgba8Target& target, RayTotals* totals) override {
    const int width = view.camera.width, height = view.camera.height;
    check_rgba8_target(target, width);
    const std::size_t pixels = trace(view, nodes, effects, totals);
    // A host target: composited into a packed device frame, then one copy of 4 bytes a pixel.
    const std::size_t pitch = target.host ? 4 * std::size_t(width) : target.pitch;
    if (target.host) rgba8_.resize(pixels, "8-bit frame");
    uint8_t* dst = target.host ? reinterpret_cast<uint8_t*>(rgba8_.data()) : target.pixels;
    const Rgba* src = image_.data();
    const Float3 background = target.background;
    cuda::parallel_for(
        "display_rgba8", pixels,
        [=] __device__(uint64_t i) { store_display_pixel(src, dst, pitch, width, i, background); },
        &timer_);
    if (target.host)
      check(cudaMemcpy2D(target.pixels, target.pitch, dst, pitch, pitch, std::size_t(height),
                         cudaMemcpyDeviceToHost),
            "8-bit frame download");
    download_totals(totals);
  }
  KernelTimer& timer() override { return timer_; }

 private:
  // The ray-casting launch into image_ (and, when totals are asked for, the per-ray counters
  // and their sum in totals_); returns the pixel count.
  std::size_t trace(FrameView view, const std::vector<CutNode>& nodes, uint32_t effects,
                    RayTotals* totals) {
    const std::size_t pixels = std::size_t(view.camera.width) * std::size_t(view.camera.height);
    nodes_.resize(nodes.size(), "cut index");
    nodes_.upload(nodes.data(), nodes.size(), 0, "cut index upload");
    image_.resize(pixels, "image");
    if (totals != nullptr) counters_.resize(pixels, "ray counters");
    view = bind_frame(view, nodes_.data(), nodes.size(), pool_.view(), tf_.data(),
                      visible_below_.data(), tf_.size(), image_.data(),
                      totals != nullptr ? counters_.data() : nullptr);
    effect_launcher<CudaFrame>(effects)(view, timer_);
    if (totals != nullptr) {
      totals_.resize(kTotalsSpread, "ray totals");
      check(cudaMemset(totals_.data(), 0, kTotalsSpread * sizeof(RayTotals)), "ray totals reset");
      sum_counters(counters_.data(), pixels, totals_.data(), timer_);
    }
    return pixels;
  }
  void download_totals(RayTotals* totals) {
    if (totals == nullptr) return;
    RayTotals parts[kTotalsSpread];
    check(cudaMemcpy(parts, totals_.data(), sizeof(parts), cudaMemcpyDeviceToHost),
          "ray totals download");
    *totals = {};
    for (const RayTotals& p : parts) {
      totals->dda_steps += p.dda_steps;
      totals->leaves += p.leaves;
    }
  }

  std::string description_;
  BrickPool<DeviceBuffer> pool_;
  DeviceBuffer<Rgba> tf_;
  DeviceBuffer<uint32_t> visible_below_;
  DeviceBuffer<CutNode> nodes_;
  DeviceBuffer<Rgba> image_;
  DeviceBuffer<RayCounters> counters_;
  DeviceBuffer<RayTotals> totals_;
  DeviceBuffer<Rgba8> rgba8_;  // a host target's frame before its download
  KernelTimer timer_;
};

}  // namespace

std::unique_ptr<RenderBackend> make_cuda_backend() {
  return std::make_unique<CudaBackend>();
}

}  // namespace svx::render
