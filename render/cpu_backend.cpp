// The TBB CPU backend: the brick pool in host memory, one parallel_for over the frame's work
// items, the effect set chosen from the table of all kEffectCount instantiations.

#include <tbb/info.h>

#include <memory>

#include "render/brick_pool.h"
#include "render/display_pixel.h"
#include "render/effect_dispatch.h"
#include "render/host_buffer.h"
#include "render/parallel_for.h"
#include "render/ray_caster.h"
#include "render/render_backend.h"

namespace svx::render {
namespace {

// One ray, compiled twice with GCC on x86-64: for x86-64-v3 (AVX2, FMA, BMI2: every x86 server
// of the last decade) and for the baseline, picked once at load time (an ifunc). The whole
// per-ray code is inlined into each clone (render/ray_caster.h forces it: a trace_ray of its own
// would be compiled once, for the baseline, and the clones would only call it). The code is
// scalar; what v3 buys is single-instruction rounding and GCC's contraction of a·b + c into
// FMA (its default in C++, as nvcc's on the GPU): bonsai's trilinear frames 1.13× faster
// (docs/RENDERING.md). A frame is byte-identical run to run on one machine; on a machine without
// AVX2 the baseline clone's unfused rounding may move a pixel by one level.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define SVX_CPU_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define SVX_CPU_CLONES
#endif
template <uint32_t E>
SVX_CPU_CLONES void trace_item(const FrameView& view, uint64_t i) {
  render_item<E>(view, i);
}

// The whole frame loop is instantiated per effect set.
template <uint32_t E>
struct CpuFrame {
  static void run(const FrameView& view, KernelTimer& timer) {
    parallel_for(
        "trace_rays", work_items(view.camera.width, view.camera.height),
        [&view](uint64_t i) { trace_item<E>(view, i); }, &timer);
  }
};

class CpuBackend final : public RenderBackend {
 public:
  std::string name() const override { return "cpu"; }
  std::string device_description() const override {
    return "CPU, " + std::to_string(tbb::info::default_concurrency()) + " TBB threads";
  }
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
    tf_ = table;
    visible_below_ = visible_below;
  }
  void render(FrameView view, const std::vector<CutNode>& nodes, uint32_t effects,
              std::vector<Rgba>& image, RayTotals* totals) override {
    const std::size_t pixels = std::size_t(view.camera.width) * std::size_t(view.camera.height);
    image.assign(pixels, Rgba{});
    if (totals != nullptr) counters_.assign(pixels, RayCounters{});
    view = bind_frame(view, nodes.data(), nodes.size(), pool_.view(), tf_.data(),
                      visible_below_.data(), tf_.size(), image.data(),
                      totals != nullptr ? counters_.data() : nullptr);
    effect_launcher<CpuFrame>(effects)(view, timer_);
    if (totals != nullptr) {
      *totals = {};
      for (const RayCounters& c : counters_) {
        totals->dda_steps += c.dda_steps;
        totals->leaves += c.leaves;
      }
    }
  }
  void render_rgba8(FrameView view, const std::vector<CutNode>& nodes, uint32_t effects,
                    const Rgba8Target& target, RayTotals* totals) override {
    if (!target.host) throw DeviceError("the cpu backend renders into host memory only");
    const int width = view.camera.width;
    check_rgba8_target(target, width);
    render(view, nodes, effects, image_, totals);
    const Rgba* src = image_.data();
    parallel_for(
        "display_rgba8", image_.size(),
        [&](uint64_t i) {
          store_display_pixel(src, target.pixels, target.pitch, width, i, target.background);
        },
        &timer_);
  }
  KernelTimer& timer() override { return timer_; }

 private:
  BrickPool<HostBuffer> pool_;
  std::vector<Rgba> image_;  // render_rgba8's float frame
  std::vector<RayCounters> counters_;
  std::vector<Rgba> tf_;
  std::vector<uint32_t> visible_below_;
  KernelTimer timer_;
};

}  // namespace

std::unique_ptr<RenderBackend> make_cpu_backend() {
  return std::make_unique<CpuBackend>();
}

#if !defined(SVX_RENDER_HAVE_CUDA)
std::unique_ptr<RenderBackend> make_cuda_backend() {
  throw DeviceError(
      "the CUDA backend is not available: svx was built without CUDA (nvcc not found at configure "
      "time)");
}
#endif

}  // namespace svx::render
