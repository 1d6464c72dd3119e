#include "render/renderer.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>
#include <thread>

#include "core/error.h"
#include "render/brick_pool.h"
#include "render/render_names.h"

namespace svx::render {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

std::unique_ptr<DatabaseReader> open_reader(const std::filesystem::path& p) {
  return std::make_unique<DatabaseReader>(p);
}

uint32_t slot_count(const DatabaseHeader& h, uint64_t budget, const std::filesystem::path& p) {
  const uint64_t per =
      pool_slot_bytes(int(h.brick_size), h.reconstruction == Reconstruction::kSplit);
  if (budget < per)
    throw InputError(
        fmt::format("{}: a brick cache of {} bytes holds no brick (one brick takes {} bytes)",
                    p.string(), budget, per));
  return uint32_t(std::min<uint64_t>(budget / per, 1u << 30));
}

// Nodes whose summaries opening reads in one pass (SummaryStore::prefetch): at most ~16 MiB of
// entries; every depth of a 2048³ database at S = 32 (37 449 nodes), the depths above the leaves'
// of a 4096³ one.
constexpr uint64_t kPrefetchNodes = uint64_t(1) << 18;

NodeKey key_of(const CutNode& n) {
  return {n.brick_depth, n.bx, n.by, n.bz};
}

}  // namespace

namespace {

// Automatic: three quarters of the cores, at most 12. Measured on a 16-core H100 host, the first
// 1080p frame of the 2048³ labels (7 057 bricks) took 1.22 s with 2 loaders, 0.65 s with 4 (the
// automatic count before), 0.36 with 8, 0.32 with 12 and 0.31–0.41 with 16 (docs/RENDERING.md):
// the loaders decode LZO, the render and upload threads need the rest.
int resolve_loader_threads(int requested) {
  if (requested > 0) return requested;
  const int cores = int(std::thread::hardware_concurrency());
  return std::clamp(cores * 3 / 4, 1, 12);
}

}  // namespace

// f(), its duration added to `ms`.
template <class F>
auto timed(double& ms, F&& f) {
  const auto start = Clock::now();
  auto result = f();
  ms += since(start) * 1e3;
  return result;
}

Renderer::Renderer(const std::filesystem::path& database, const RendererOptions& options)
    : reader_(timed(open_stats_.database_ms, [&] { return open_reader(database); })),
      summaries_(timed(open_stats_.database_ms, [&] { return SummaryStore(*reader_); })),
      cache_(slot_count(reader_->header(), options.cache_bytes, database)),
      loader_(
          std::make_unique<BrickLoader>(*reader_, resolve_loader_threads(options.loader_threads))) {
  const DatabaseHeader& h = reader_->header();
  // The backend (the CUDA context: 0.22-0.39 s on an H100 host) and its pool in the background,
  // while the first frame selects its cut and its bricks are read and decoded; the frame waits
  // for them when it first uploads (ready_backend).
  pending_backend_ =
      std::async(std::launch::async,
                 [kind = options.backend, slots = cache_.slots(), brick_size = int(h.brick_size),
                  split = h.reconstruction == Reconstruction::kSplit] {
                   MadeBackend made;
                   made.backend = timed(made.backend_ms, [&] {
                     return kind == BackendKind::kCuda ? make_cuda_backend() : make_cpu_backend();
                   });
                   timed(made.pool_ms, [&] {
                     made.backend->allocate(slots, brick_size, split);
                     return 0;
                   });
                   return made;
                 });
  // Meanwhile the summaries the first cuts need, in one pass (render/summary_store.h).
  timed(open_stats_.summaries_ms, [&] { return summaries_.prefetch(kPrefetchNodes); });
  // Until a transfer function is set, everything is transparent.
  TransferFunction none;
  none.kind = h.value_kind;
  set_transfer_function(none);
}

Renderer::~Renderer() {
  loader_.reset();
}

RenderBackend& Renderer::ready_backend() {
  if (!backend_) {
    if (backend_failure_) std::rethrow_exception(backend_failure_);
    const auto start = Clock::now();
    try {
      MadeBackend made = pending_backend_.get();
      backend_ = std::move(made.backend);
      open_stats_.backend_ms = made.backend_ms;
      open_stats_.pool_ms = made.pool_ms;
    } catch (...) {
      backend_failure_ = std::current_exception();  // the same error for every later call
      throw;
    }
    open_stats_.waited_ms = since(start) * 1e3;
  }
  if (pushed_tf_version_ != tf_version_) {
    backend_->set_transfer(table_.entries(), table_.visible_below());
    pushed_tf_version_ = tf_version_;
  }
  return *backend_;
}

Mode Renderer::default_mode() const {
  return mode_for(header().reconstruction);
}

void Renderer::set_transfer_function(const TransferFunction& tf) {
  table_ = TransferTable(tf, header().value_bits);
  ++tf_version_;  // the cut's transparent nodes change with it; the backend's table at the next
                  // frame (ready_backend)
}

uint64_t Renderer::integrate(std::vector<LoadedBrick>& bricks,
                             const std::unordered_set<NodeKey, NodeKeyHash>* only) {
  RenderBackend& device = ready_backend();  // the first frame's first batch waits here
  const auto start = Clock::now();
  // The cache's bookkeeping in order, then the copies into the pool side by side: one thread's
  // copies run at a few GB/s (a host memcpy per array, and for CUDA the staging into pinned
  // memory), a first frame's cut holds gigabytes.
  std::vector<std::pair<uint32_t, const LoadedBrick*>> to_upload;
  for (LoadedBrick& b : bricks) {
    if (b.missing()) {
      absent_.emplace(b.key, b.reason());
      continue;
    }
    if (only != nullptr && only->count(b.key) == 0) continue;
    if (cache_.find(b.key)) continue;
    const auto slot = cache_.insert(b.key, frame_);
    if (!slot) {
      // The cut never holds more bricks than slots, so a brick the frame waits for always fits.
      if (only != nullptr) throw Error("brick cache: no free slot for a brick of the cut");
      continue;  // progressive: every slot is drawn this frame; dropped, requested again later
    }
    to_upload.emplace_back(*slot, &b);
  }
  tbb::parallel_for(std::size_t(0), to_upload.size(), [&](std::size_t i) {
    const auto [slot, b] = to_upload[i];
    if (b->split) {
      device.upload_split(slot, b->split->plane_codes().data(), b->split->front().data(),
                          b->split->back().data(), b->ranges.data());
    } else {
      device.upload_grid(slot, b->grid->values().data(), b->ranges.data());
    }
  });
  upload_seconds_ += since(start);
  return to_upload.size();
}

FrameStats Renderer::render(const FrameSettings& settings, std::vector<Rgba>& image) {
  return render_frame(settings, &image, nullptr);
}

FrameStats Renderer::render_rgba8(const FrameSettings& settings, const Rgba8Target& target) {
  if (!target.host && !ready_backend().renders_rgba8())  // before the cut: nothing requested
    throw DeviceError("the " + backend_->name() + " backend renders into host memory only");
  return render_frame(settings, nullptr, &target);
}

// Fixes every brick leaf of cut_ to its cache slot, loading what is missing (wait_complete) or
// drawing it from a resident ancestor meanwhile (progressive), into `stats`.
void Renderer::resolve_cut(const FrameSettings& settings, FrameStats& stats) {
  LodCut& cut = cut_;
  // Points a brick leaf at the brick of its nearest resident ancestor (a stand-in); the
  // ancestor's key, or nullopt with the leaf left as it was when none is resident.
  auto draw_from_ancestor = [&](CutNode& n, NodeKey k) -> std::optional<NodeKey> {
    while (k.depth > 0) {
      k = k.parent();
      if (const auto slot = cache_.find(k)) {
        cache_.touch(*slot, frame_);
        n.slot = *slot;
        n.brick_depth = k.depth;
        n.bx = k.x;
        n.by = k.y;
        n.bz = k.z;
        return k;
      }
    }
    return std::nullopt;
  };

  // Leaves whose own brick is resident take its slot; the rest are wanted.
  std::vector<uint32_t> wanted;
  auto resolve_resident = [&](std::vector<uint32_t>& leaves) {
    std::vector<uint32_t> still;
    for (uint32_t i : leaves) {
      CutNode& n = cut.nodes[i];
      const NodeKey k = key_of(n);
      if (const auto broken = absent_.find(k); broken != absent_.end()) {
        // Its record is missing or corrupt: the nearest resident ancestor's brick stands in.
        const std::optional<NodeKey> stand_in = draw_from_ancestor(n, k);
        if (!stand_in) n.kind = kEmpty;
        ++stats.broken;
        if (stats.broken_bricks.size() < kMaxBrokenListed)
          stats.broken_bricks.push_back(BrokenBrick{k, broken->second, stand_in});
        continue;
      }
      if (const auto slot = cache_.find(k)) {
        cache_.touch(*slot, frame_);
        n.slot = *slot;
      } else {
        still.push_back(i);
      }
    }
    leaves.swap(still);
  };
  wanted = cut.brick_leaves;
  resolve_resident(wanted);

  if (settings.wait_complete) {
    const auto wait_start = Clock::now();
    std::unordered_set<NodeKey, NodeKeyHash> need;
    std::vector<NodeKey> keys;
    for (uint32_t i : wanted) {
      keys.push_back(key_of(cut.nodes[i]));
      need.insert(keys.back());
    }
    loader_->request(keys);
    while (!wanted.empty()) {
      auto batch = loader_->take(true);
      if (batch.empty() && loader_->pending() == 0) {
        // Requests can only vanish if replaced; ask again for what is left.
        keys.clear();
        for (uint32_t i : wanted) keys.push_back(key_of(cut.nodes[i]));
        loader_->request(keys);
        continue;
      }
      stats.bricks_uploaded += integrate(batch, &need);
      resolve_resident(wanted);
    }
    stats.wait_seconds = since(wait_start) - upload_seconds_;
  } else {
    // Loaded bricks, a batch at a time, while the frame's upload budget lasts.
    const auto upload_start = Clock::now();
    for (;;) {
      auto batch = loader_->take(false, kUploadBatch);
      if (batch.empty()) break;
      stats.bricks_uploaded += integrate(batch, nullptr);
      if (since(upload_start) * 1e3 >= settings.upload_budget_ms) break;
    }
    stats.bricks_waiting = loader_->ready();
    resolve_resident(wanted);
    std::vector<NodeKey> keys;
    for (uint32_t i : wanted) {
      CutNode& n = cut.nodes[i];
      const NodeKey own = key_of(n);
      keys.push_back(own);
      if (draw_from_ancestor(n, own)) {
        ++stats.stand_ins;
      } else {
        n.kind = kEmpty;
        ++stats.holes;
      }
    }
    loader_->request(keys);
    stats.complete = wanted.empty();
    stats.settled = wanted.empty();
  }
  if (stats.broken > 0) stats.complete = false;
}

FrameStats Renderer::render_frame(const FrameSettings& settings, std::vector<Rgba>* image,
                                  const Rgba8Target* target) {
  const auto start = Clock::now();
  ++frame_;
  upload_seconds_ = 0.0;
  FrameStats stats;
  stats.frame = frame_;
  const Mode expected = default_mode();
  const bool grid_mode = settings.params.mode != Mode::kSplit;
  if ((expected == Mode::kSplit) == grid_mode)
    throw InputError(fmt::format(
        "{}: the database holds {} bricks; mode '{}' cannot draw them", reader_->path().string(),
        reconstruction_name(header().reconstruction), grid_mode ? "nearest/trilinear" : "split"));

  CutSettings cs = settings.cut;
  cs.max_bricks = cache_.slots();
  if (settings.level) force_level(cs, *settings.level);
  // The cut depends on the view, the cut settings and the transfer function only: the same again
  // is the same cut. Drawn complete last time, with the cache unchanged since, it is also the same
  // resolved cut, slots and all (a steady frame, an effect or lighting change, a refined frame
  // seen again).
  const bool same_view = memo_.valid && memo_.tf_version == tf_version_ &&
                         std::memcmp(&memo_.camera, &settings.camera, sizeof(CameraView)) == 0 &&
                         memo_.settings == cs;
  const bool same_resolution = same_view && memo_.complete &&
                               memo_.cache_changes == cache_.changes() &&
                               memo_.absent == absent_.size();
  if (!same_view) {
    select_cut(summaries_, header(), settings.camera, table_, cs, cut_);
    stats.cut_seconds = cut_.stats.seconds;
    unresolved_nodes_ = cut_.nodes;
    memo_ = {true, settings.camera, cs, tf_version_, false, 0, 0};
  } else if (!same_resolution) {
    stats.cut_reused = true;
    const auto copy_start = Clock::now();
    cut_.nodes = unresolved_nodes_;  // resolution rewrites slots and stand-ins
    stats.cut_seconds = since(copy_start);
  }
  if (same_resolution) {
    stats.cut_reused = stats.resolution_reused = true;
    stats.bricks_waiting = loader_->ready();  // complete and settled, nothing requested
  } else {
    resolve_cut(settings, stats);
    memo_.complete = stats.complete;
    memo_.cache_changes = cache_.changes();
    memo_.absent = absent_.size();
  }
  const LodCut& cut = cut_;
  stats.upload_seconds = upload_seconds_;

  FrameView view;
  view.camera = settings.camera;
  view.geometry = volume_geometry(header());
  view.params = settings.params;
  RayTotals totals;
  const auto kernel_start = Clock::now();
  RayTotals* counted = settings.count_steps ? &totals : nullptr;
  RenderBackend& device = ready_backend();
  if (target != nullptr) {
    device.render_rgba8(view, cut.nodes, settings.effects, *target, counted);
  } else {
    device.render(view, cut.nodes, settings.effects, *image, counted);
  }
  stats.kernel_seconds = since(kernel_start);
  stats.dda_steps = totals.dda_steps;
  stats.leaves_entered = totals.leaves;
  stats.rays = uint64_t(settings.camera.width) * uint64_t(settings.camera.height);
  stats.cut = cut.stats;
  stats.summaries_read = summaries_.reads();
  stats.cache_slots = cache_.slots();
  stats.bricks_resident = cache_.resident();
  stats.loader = loader_->counters();
  stats.seconds = since(start);
  return stats;
}

std::string describe(const BrokenBrick& b) {
  auto key = [](const NodeKey& k) {
    return fmt::format("d{} ({}, {}, {})", k.depth, k.x, k.y, k.z);
  };
  return fmt::format("brick {}: {}; drawn {}", key(b.key), b.reason,
                     b.stand_in ? "from its ancestor " + key(*b.stand_in) : std::string("empty"));
}

namespace {
nlohmann::json broken_json(const std::vector<BrokenBrick>& bricks) {
  nlohmann::json out = nlohmann::json::array();
  for (const BrokenBrick& b : bricks) {
    nlohmann::json j = {{"key", {b.key.depth, b.key.x, b.key.y, b.key.z}}, {"reason", b.reason}};
    if (b.stand_in)
      j["stand_in"] = {b.stand_in->depth, b.stand_in->x, b.stand_in->y, b.stand_in->z};
    out.push_back(std::move(j));
  }
  return out;
}
}  // namespace

nlohmann::json to_json(const FrameStats& s) {
  return {
      {"frame", s.frame},
      {"frame_ms", s.seconds * 1e3},
      {"cut_ms", s.cut_seconds * 1e3},
      {"wait_ms", s.wait_seconds * 1e3},
      {"upload_ms", s.upload_seconds * 1e3},
      {"kernel_ms", s.kernel_seconds * 1e3},
      {"cut",
       {{"nodes", s.cut.nodes},
        {"brick_leaves", s.cut.brick_leaves},
        {"constant_leaves", s.cut.constant_leaves},
        {"empty_leaves", s.cut.empty_leaves},
        {"transparent_skipped", s.cut.transparent},
        {"frustum_culled", s.cut.culled},
        {"max_depth", s.cut.max_depth},
        {"budget_limited", s.cut.budget_limited},
        {"reused", s.cut_reused},
        {"resolution_reused", s.resolution_reused}}},
      {"summaries_read", s.summaries_read},
      {"cache",
       {{"slots", s.cache_slots},
        {"resident", s.bricks_resident},
        {"uploaded", s.bricks_uploaded},
        {"waiting", s.bricks_waiting}}},
      {"stand_ins", s.stand_ins},
      {"holes", s.holes},
      {"complete", s.complete},
      {"settled", s.settled},
      {"broken", s.broken},
      {"broken_bricks", broken_json(s.broken_bricks)},
      {"loader",
       {{"requested", s.loader.requested},
        {"loaded", s.loader.loaded},
        {"bytes_read", s.loader.bytes},
        {"missing", s.loader.missing},
        {"errors", s.loader.errors}}},
      {"rays", s.rays},
      {"dda_steps", s.dda_steps},
      {"leaves_entered", s.leaves_entered},
  };
}

}  // namespace svx::render
