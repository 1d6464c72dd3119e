#include "render/lod_cut.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "core/error.h"

namespace svx::render {
namespace {

struct Box {
  Float3 lo, hi;
};

// The four side planes of the view frustum through the eye, normals pointing inwards; a box
// is culled when all its corners are outside one of them (conservative).
struct Frustum {
  Float3 normal[4];
  Float3 eye;

  explicit Frustum(const CameraView& c) : eye(c.eye) {
    const Float3 corners[4] = {c.forward - c.right - c.up, c.forward + c.right - c.up,
                               c.forward + c.right + c.up, c.forward - c.right + c.up};
    for (int i = 0; i < 4; ++i) {
      Float3 n = cross(corners[i], corners[(i + 1) % 4]);
      if (dot(n, c.forward) < 0.0f) n = n * -1.0f;
      normal[i] = n;
    }
  }
  bool outside(const Box& b) const {
    for (const Float3& n : normal) {
      bool all_out = true;
      for (int k = 0; k < 8 && all_out; ++k) {
        const Float3 p{(k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y,
                       (k & 4) ? b.hi.z : b.lo.z};
        if (dot(n, p - eye) >= 0.0f) all_out = false;
      }
      if (all_out) return true;
    }
    return false;
  }
};

float distance_to_box(Float3 p, const Box& b) {
  const float dx = std::max({b.lo.x - p.x, 0.0f, p.x - b.hi.x});
  const float dy = std::max({b.lo.y - p.y, 0.0f, p.y - b.hi.y});
  const float dz = std::max({b.lo.z - p.z, 0.0f, p.z - b.hi.z});
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}

}  // namespace

void force_level(CutSettings& settings, uint32_t depth) {
  settings.max_depth = depth;
  settings.pixel_tolerance = 0.0f;
  settings.refine_constant = true;
}

uint32_t checked_level(int level, const DatabaseHeader& header, const char* what) {
  if (level < 0 || level >= int(header.depth_count)) {
    throw InputError(fmt::format("{} {}: the database's levels are depths 0 (root) to {} (leaves)",
                                 what, level, int(header.depth_count) - 1));
  }
  return uint32_t(level);
}

VolumeGeometry volume_geometry(const DatabaseHeader& h) {
  VolumeGeometry g;
  g.spacing = {float(h.spacing[0]), float(h.spacing[1]), float(h.spacing[2])};
  g.extent = {float(double(h.dims.x) * h.spacing[0]), float(double(h.dims.y) * h.spacing[1]),
              float(double(h.dims.z) * h.spacing[2])};
  g.brick_size = h.brick_size;
  g.depth_count = h.depth_count;
  g.block_width = h.block_width;
  return g;
}

void select_cut(SummaryStore& summaries, const DatabaseHeader& header, const CameraView& camera,
                const TransferTable& tf, const CutSettings& settings, LodCut& cut) {
  const auto start = std::chrono::steady_clock::now();
  const VolumeGeometry g = volume_geometry(header);
  const Frustum frustum(camera);
  const uint32_t leaf_depth = uint32_t(header.depth_count - 1);
  const float max_spacing = std::max({g.spacing.x, g.spacing.y, g.spacing.z});

  std::vector<NodeKey>& keys = cut.scratch.keys;
  std::vector<SummaryStore::Ref>& refs = cut.scratch.summaries;
  std::vector<uint8_t>& hidden = cut.scratch.hidden;

  auto node_box = [&](const NodeKey& k) {
    const double w = double(header.node_width(k.depth));
    Box b;
    b.lo = {float(double(k.x) * w * header.spacing[0]), float(double(k.y) * w * header.spacing[1]),
            float(double(k.z) * w * header.spacing[2])};
    b.hi = {std::min(float(double(k.x + 1) * w * header.spacing[0]), g.extent.x),
            std::min(float(double(k.y + 1) * w * header.spacing[1]), g.extent.y),
            std::min(float(double(k.z + 1) * w * header.spacing[2]), g.extent.z)};
    return b;
  };
  // Classifies a node into a leaf of the cut.
  bool last_hidden = false;
  auto classify = [&](const NodeKey& k, SummaryStore::Ref ref) {
    last_hidden = false;
    CutNode n;
    n.kind = kEmpty;
    n.brick_depth = k.depth;
    n.bx = k.x;
    n.by = k.y;
    n.bz = k.z;
    const NodeSummary* s = summaries.summary(ref);  // null outside the volume
    if (s == nullptr) return n;
    if (!tf.visible(*s)) {
      ++cut.stats.transparent;
      last_hidden = true;
      return n;
    }
    if (settings.frustum_cull && frustum.outside(node_box(k))) {
      ++cut.stats.culled;
      return n;
    }
    if (s->is_constant()) {
      n.kind = kConstant;
      n.value = s->min_value;
    } else {
      n.kind = kBrick;
    }
    return n;
  };
  auto projected = [&](const NodeKey& k) {
    const float d = distance_to_box(camera.eye, node_box(k));
    const float cell =
        float(header.block_width) * float(uint64_t(1) << (leaf_depth - k.depth)) * max_spacing;
    return d <= 0.0f ? std::numeric_limits<float>::infinity() : cell * camera.focal_px / d;
  };

  using Item = LodCut::FrontierItem;
  // refine_constant: constant nodes, and nodes transparent at their own level, may hold visible
  // detail below (their summary describes their own cells only), so they are refined too.
  auto refinable = [&](const CutNode& n, bool transparent) {
    return n.kind == kBrick || (settings.refine_constant && (n.kind == kConstant || transparent));
  };
  const NodeKey root{0, 0, 0, 0};

  // Refines the cut from the root. Unless the brick budget stops a refinement, the order does
  // not matter — every node whose cells project larger than the tolerance is refined, whichever
  // comes first — so the frontier is a plain stack, without a heap's cost (a third of the cut's
  // time in the profile). The budget needs largest first: a stack run that meets it returns
  // false, and the caller starts again with the frontier kept as a heap (`largest_first`).
  std::vector<Item>& frontier = cut.scratch.frontier;
  auto refine = [&](bool largest_first) {
    auto push = [&](Item item) {
      frontier.push_back(item);
      if (largest_first) std::push_heap(frontier.begin(), frontier.end());
    };
    auto take = [&] {
      if (largest_first) std::pop_heap(frontier.begin(), frontier.end());
      const Item item = frontier.back();
      frontier.pop_back();
      return item;
    };
    frontier.clear();
    cut.nodes.clear();
    cut.brick_leaves.clear();
    cut.stats = CutStats{};
    keys.clear();
    refs.clear();
    hidden.clear();
    cut.nodes.push_back(classify(root, SummaryStore::kRoot));
    hidden.push_back(last_hidden ? 1 : 0);
    keys.push_back(root);
    refs.push_back(SummaryStore::kRoot);
    uint64_t bricks = cut.nodes[0].kind == kBrick ? 1 : 0;
    if (bricks > settings.max_bricks) {
      if (!largest_first) return false;
      cut.stats.budget_limited = true;
    }
    if (refinable(cut.nodes[0], hidden[0] != 0)) push({projected(root), 0});
    while (!frontier.empty()) {
      const Item it = take();
      const NodeKey k = keys[it.index];
      if (k.depth >= leaf_depth || k.depth >= settings.max_depth ||
          it.size <= settings.pixel_tolerance)
        continue;
      const uint64_t own = cut.nodes[it.index].kind == kBrick ? 1 : 0;
      const SummaryStore::Ref first_ref = summaries.children(refs[it.index], k);
      if (own == 0) {  // a constant node (refine_constant): only if its children were stored
        bool any = false;
        for (unsigned c = 0; c < 8 && !any; ++c) any = summaries.summary(first_ref + c) != nullptr;
        if (!any) continue;
      }
      CutNode children[8];
      bool child_hidden[8];
      uint64_t child_bricks = 0;
      for (unsigned c = 0; c < 8; ++c) {
        children[c] = classify(k.child(c), first_ref + c);
        child_hidden[c] = last_hidden;
        if (children[c].kind == kBrick) ++child_bricks;
      }
      if (bricks - own + child_bricks > settings.max_bricks) {
        if (!largest_first) return false;
        cut.stats.budget_limited = true;
        continue;
      }
      bricks = bricks - own + child_bricks;
      const uint32_t first = uint32_t(cut.nodes.size());
      cut.nodes[it.index].kind = kInner;
      cut.nodes[it.index].first_child = first;
      for (unsigned c = 0; c < 8; ++c) {
        cut.nodes.push_back(children[c]);
        hidden.push_back(child_hidden[c] ? 1 : 0);
        keys.push_back(k.child(c));
        refs.push_back(first_ref + c);
        if (refinable(children[c], child_hidden[c])) push({projected(k.child(c)), first + c});
      }
    }
    return true;
  };
  if (!refine(false)) refine(true);

  for (uint32_t i = 0; i < cut.nodes.size(); ++i) {
    const CutNode& n = cut.nodes[i];
    cut.stats.max_depth = std::max(cut.stats.max_depth, int(keys[i].depth));
    switch (n.kind) {
      case kBrick:
        cut.brick_leaves.push_back(i);
        break;
      case kConstant:
        ++cut.stats.constant_leaves;
        break;
      case kEmpty:
        ++cut.stats.empty_leaves;
        break;
      default:
        break;
    }
  }
  // Coarse first: the loader serves them in this order, so stand-ins arrive before detail. A
  // stable counting sort by depth (the index order within a depth kept).
  std::vector<uint32_t>& first_of_depth = cut.scratch.depth_starts;
  first_of_depth.assign(header.depth_count + 1, 0);
  for (uint32_t i : cut.brick_leaves) ++first_of_depth[cut.nodes[i].brick_depth + 1];
  for (std::size_t d = 1; d < first_of_depth.size(); ++d)
    first_of_depth[d] += first_of_depth[d - 1];
  std::vector<uint32_t>& by_depth = cut.scratch.by_depth;
  by_depth.resize(cut.brick_leaves.size());
  for (uint32_t i : cut.brick_leaves) by_depth[first_of_depth[cut.nodes[i].brick_depth]++] = i;
  cut.brick_leaves.swap(by_depth);
  cut.stats.nodes = cut.nodes.size();
  cut.stats.brick_leaves = cut.brick_leaves.size();
  cut.stats.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace svx::render
