// The TBB CPU backend: the brick pool in host memory, one parallel_for over the frame's work
// items, the effect set chosen from a table of all kEffectCount instantiations.

#include <tbb/info.h>

#include <array>
#include <memory>
#include <utility>

#include "render/parallel_for.h"
#include "render/ray_caster.h"
#include "render/render_backend.h"

namespace svx::render {
namespace {

// The whole frame loop is instantiated per effect set, so the per-ray call inlines into it.
template <uint32_t E>
void run_frame(const FrameView& view, KernelTimer& timer) {
  parallel_for(
      "trace_rays", work_items(view.camera.width, view.camera.height),
      [&view](uint64_t i) { render_item<E>(view, i); }, &timer);
}

using FrameFn = void (*)(const FrameView&, KernelTimer&);
template <std::size_t... I>
constexpr std::array<FrameFn, sizeof...(I)> make_table(std::index_sequence<I...>) {
  return {&run_frame<uint32_t(I)>...};
}
constexpr auto kFrameTable = make_table(std::make_index_sequence<kEffectCount>{});

class CpuBackend final : public RenderBackend {
 public:
  std::string name() const override { return "cpu"; }
  std::string device_description() const override {
    return "CPU, " + std::to_string(tbb::info::default_concurrency()) + " TBB threads";
  }
  void allocate(uint32_t slots, uint64_t cells, bool split) override {
    cells_ = cells;
    // Uninitialised (new T[n], not a vector): a large budget costs address space, not time;
    // pages are committed as bricks arrive. A slot is only read after its upload.
    const std::size_t n = std::size_t(slots) * cells;
    codes_.reset(split ? new uint32_t[n] : nullptr);
    front_.reset(split ? new uint16_t[n] : nullptr);
    back_.reset(split ? new uint16_t[n] : nullptr);
    grid_.reset(split ? nullptr : new uint16_t[n]);
  }
  void upload_split(uint32_t slot, const uint32_t* codes, const uint16_t* front,
                    const uint16_t* back) override {
    const std::size_t o = std::size_t(slot) * cells_;
    std::copy(codes, codes + cells_, codes_.get() + o);
    std::copy(front, front + cells_, front_.get() + o);
    std::copy(back, back + cells_, back_.get() + o);
  }
  void upload_grid(uint32_t slot, const uint16_t* values) override {
    std::copy(values, values + cells_, grid_.get() + std::size_t(slot) * cells_);
  }
  void set_transfer(const std::vector<Rgba>& table) override { tf_ = table; }
  void render(FrameView view, const std::vector<CutNode>& nodes, uint32_t effects,
              std::vector<Rgba>& image, std::vector<RayCounters>* counters) override {
    const std::size_t pixels = std::size_t(view.camera.width) * std::size_t(view.camera.height);
    image.assign(pixels, Rgba{});
    if (counters != nullptr) counters->assign(pixels, RayCounters{});
    view.nodes = nodes.data();
    view.node_count = uint32_t(nodes.size());
    view.pool = {codes_.get(), front_.get(), back_.get(), grid_.get(), cells_};
    view.tf = {tf_.data(), uint32_t(tf_.size())};
    view.image = image.data();
    view.counters = counters != nullptr ? counters->data() : nullptr;
    kFrameTable[effects & (kEffectCount - 1)](view, timer_);
  }
  KernelTimer& timer() override { return timer_; }

 private:
  uint64_t cells_ = 0;
  std::unique_ptr<uint32_t[]> codes_;
  std::unique_ptr<uint16_t[]> front_, back_, grid_;
  std::vector<Rgba> tf_;
  KernelTimer timer_;
};

}  // namespace

std::unique_ptr<RenderBackend> make_cpu_backend() { return std::make_unique<CpuBackend>(); }

#if !defined(SVX_RENDER_HAVE_CUDA)
std::unique_ptr<RenderBackend> make_cuda_backend() {
  throw DeviceError("the CUDA backend is not available: svx was built without CUDA (nvcc not found at configure time)");
}
#endif

}  // namespace svx::render
