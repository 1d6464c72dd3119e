#pragma once
// One frame, end to end (ARCHITECTURE §4): choose the cut on the CPU (render/lod_cut.h), bring its
// bricks into the cache (render/brick_cache.h) from the loader threads
// (render/brick_loader.h), fix each brick leaf to a cache slot — or, while its brick is still
// loading, to the nearest resident ancestor's — and hand the flattened cut to the backend,
// which traces every pixel (render/ray_caster.h).
//
// wait_complete = true (headless renders, tests) blocks until every brick of the cut is
// resident, so the image is the cut's exact rendering; false (interactive) never blocks: what
// is missing is requested and drawn from the coarser stand-in meanwhile.

#include <cstdint>
#include <exception>
#include <filesystem>
#include <future>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "db/database_reader.h"
#include "render/brick_cache.h"
#include "render/brick_loader.h"
#include "render/lod_cut.h"
#include "render/render_backend.h"
#include "render/summary_store.h"
#include "render/transfer_function.h"

namespace svx::render {

struct RendererOptions {
  BackendKind backend = BackendKind::kCpu;
  uint64_t cache_bytes = uint64_t(1) << 30;  // brick pool budget (device memory for CUDA)
  // Brick loader threads (Berkeley DB reads + LZO decoding); 0 = automatic: three quarters of
  // the cores, at most 12 (on a 16-core H100 host the first 1920×1080 frame of a 2048³ volume
  // took 653 ms with 4 loaders and 324–339 ms with 12; 16 gained nothing: docs/RENDERING.md).
  int loader_threads = 0;
};

inline constexpr double kDefaultUploadBudgetMs = 8.0;

// One frame's input, usually made by frame_settings() from the settings chain
// (render/render_settings.h, also svx-accuracy's); tests fill it directly.
struct FrameSettings {
  CameraView camera;
  RenderParams params;  // mode must suit the database: split, or nearest/trilinear on grids
  uint32_t effects = 0;
  // Pixel tolerance, depth limit, constant refinement, frustum culling; max_bricks is the
  // renderer's (the cache's slot count).
  CutSettings cut;
  // Exactly this octree depth (force_level in render/lod_cut.h): overrides the cut's tolerance,
  // depth limit and constant refinement.
  std::optional<uint32_t> level;
  bool wait_complete = true;
  // Progressive frames (wait_complete false) move loaded bricks into the pool, kUploadBatch at a
  // time, until this much of the frame has gone to it; the rest wait in the loader for the next
  // frame (at least one batch per frame). Without it, the frame after a cut's bricks arrive
  // uploads them all at once (2048³ labels, 1 762 bricks: 60 ms of a 68 ms frame on an H100).
  double upload_budget_ms = kDefaultUploadBudgetMs;
  bool count_steps = true;  // per-ray counters (DDA steps) for the stats
};

// A brick of the cut that could not be drawn from its own record.
struct BrokenBrick {
  NodeKey key;
  std::string reason;               // the record's error, or "no brick record"
  std::optional<NodeKey> stand_in;  // the ancestor whose brick was drawn instead
};
inline constexpr std::size_t kMaxBrokenListed = 16;

// "brick d3 (1, 2, 0): <reason>; drawn from its ancestor d2 (0, 1, 0)" (or "; drawn empty").
std::string describe(const BrokenBrick& b);

struct FrameStats {
  uint64_t frame = 0;
  double seconds = 0.0;      // the whole frame
  double cut_seconds = 0.0;  // cut selection
  // The view, cut settings and transfer function were the last frame's: its cut drawn again
  // (cut_reused), with its slots too when it was complete and the cache has not changed since
  // (resolution_reused).
  bool cut_reused = false;
  bool resolution_reused = false;
  double wait_seconds = 0.0;    // blocked on the loader (wait_complete)
  double upload_seconds = 0.0;  // bricks into the pool
  double kernel_seconds = 0.0;  // the backend's frame: ray casting, display, copy to the host
  CutStats cut;
  uint64_t summaries_read = 0;  // node summaries read from the database so far
  uint32_t cache_slots = 0;
  uint32_t bricks_resident = 0;
  uint64_t bricks_uploaded = 0;  // this frame
  uint64_t bricks_waiting = 0;   // loaded, left in the loader by the upload budget (progressive)
  uint64_t stand_ins = 0;        // brick leaves drawn from an ancestor (progressive)
  uint64_t holes = 0;            // brick leaves with nothing resident to draw (progressive)
  bool complete = true;          // every brick of the cut was drawn from its own brick
  // Nothing of the cut is still loading: complete, or what lacks is a broken record (which no
  // later frame will load: the viewer stops refining).
  bool settled = true;
  // Brick leaves of the cut whose record is missing or corrupt (drawn from a resident
  // ancestor's brick when there is one, else empty): complete is false when there are any.
  uint64_t broken = 0;
  std::vector<BrokenBrick> broken_bricks;  // the first kMaxBrokenListed of them
  LoaderCounters loader;                   // totals since the renderer opened the database
  uint64_t rays = 0;
  uint64_t dda_steps = 0;
  uint64_t leaves_entered = 0;
};

nlohmann::json to_json(const FrameStats& s);

// Where opening went (milliseconds): the backend (for CUDA, the device's context), the database
// and its root summary, the coarse depths' summaries (SummaryStore::prefetch, while the backend
// is made), the brick pool (and, for CUDA, the upload staging buffers). The backend
// and its pool are made on a thread of their own, started once the database is open, while the
// first frame selects its cut and its bricks are read and decoded (which needs no device);
// `waited_ms` is how long the render thread then waited for them, the part of backend_ms +
// pool_ms that was not hidden (within the first waited-for frame's wait_ms).
struct OpenStats {
  double backend_ms = 0.0;
  double database_ms = 0.0;
  double summaries_ms = 0.0;
  double pool_ms = 0.0;
  double waited_ms = 0.0;
};

class Renderer {
 public:
  // Throws IoError / FormatError for the database, InputError when the cache budget cannot
  // hold one brick. The backend is made in the background (OpenStats): DeviceError, when it
  // cannot run, comes from the first call that needs it (backend(), open_stats(), a frame).
  Renderer(const std::filesystem::path& database, const RendererOptions& options);
  ~Renderer();

  const DatabaseHeader& header() const { return reader_->header(); }
  const DatabaseReader& database() const { return *reader_; }
  // Waits for the backend and its pool (OpenStats).
  RenderBackend& backend() { return ready_backend(); }
  // The mode that suits the database: split for split bricks, trilinear for linear pyramids,
  // nearest for nearest pyramids.
  Mode default_mode() const;

  void set_transfer_function(const TransferFunction& tf);
  const TransferTable& transfer_table() const { return table_; }

  FrameStats render(const FrameSettings& settings, std::vector<Rgba>& image);
  // The same frame written by the backend into `target` (8-bit, displayed over its
  // background) instead of a float image: svx-render's PNG frames (a host target, any
  // backend) and the viewer's CUDA–OpenGL interop path (a device target: needs
  // backend().renders_rgba8(), DeviceError otherwise).
  FrameStats render_rgba8(const FrameSettings& settings, const Rgba8Target& target);

  LoaderCounters loader_counters() const { return loader_->counters(); }
  // Keys queued or being read by the loader threads (the viewer's overlay, docs/VIEWER.md).
  std::size_t loader_pending() const { return loader_->pending(); }
  const BrickCache& cache() const { return cache_; }
  // Waits for the backend, whose times it includes.
  const OpenStats& open_stats() {
    ready_backend();
    return open_stats_;
  }

  // Bricks a progressive frame moves into the pool between two looks at its upload budget.
  static constexpr std::size_t kUploadBatch = 32;

 private:
  // The backend with its pool allocated and the current transfer table, waiting for the thread
  // that makes them the first time (rethrowing its error).
  RenderBackend& ready_backend();
  uint64_t integrate(std::vector<LoadedBrick>& bricks,
                     const std::unordered_set<NodeKey, NodeKeyHash>* only);
  void resolve_cut(const FrameSettings& settings, FrameStats& stats);
  // Both render calls: the frame goes to `image` when target is null, else to *target.
  FrameStats render_frame(const FrameSettings& settings, std::vector<Rgba>* image,
                          const Rgba8Target* target);

  OpenStats open_stats_;  // before the members it times
  // The backend as its thread makes it (with its pool and times), started once the database is
  // open; then backend_, or the error it failed with. The task owns copies of what it reads.
  struct MadeBackend {
    std::unique_ptr<RenderBackend> backend;
    double backend_ms = 0.0;
    double pool_ms = 0.0;
  };
  std::future<MadeBackend> pending_backend_;
  std::unique_ptr<RenderBackend> backend_;
  std::exception_ptr backend_failure_;
  uint64_t pushed_tf_version_ = 0;  // the transfer table backend_ holds
  std::unique_ptr<DatabaseReader> reader_;
  SummaryStore summaries_;
  BrickCache cache_;
  std::unique_ptr<BrickLoader> loader_;
  TransferTable table_;
  LodCut cut_;  // the frame's cut; kept, so that the next frame's reuses its memory
  std::vector<CutNode> unresolved_nodes_;  // cut_'s nodes as select_cut made them
  // What cut_ was made from, and whether its resolution drew every brick leaf from its own brick
  // with the cache as it is now (render_frame then draws cut_ again as it stands).
  struct CutMemo {
    bool valid = false;
    CameraView camera;
    CutSettings settings;
    uint64_t tf_version = 0;
    bool complete = false;
    uint64_t cache_changes = 0;
    std::size_t absent = 0;
  } memo_;
  uint64_t tf_version_ = 0;
  // Keys the loader could not load, with the reason: never requested again.
  std::unordered_map<NodeKey, std::string, NodeKeyHash> absent_;
  uint64_t frame_ = 0;
  double upload_seconds_ = 0.0;
};

}  // namespace svx::render
