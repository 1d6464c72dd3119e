// Atlases as users bring them (issue 11): an int16 NIfTI atlas with labels −1, 0, 1 … 700 with
// gaps and a uint16 NRRD atlas with labels above 1000, written by the test
// (tests/render/label_tiles.h), built with svx-build's defaults, read back through the reader
// API (every stored value equals the input's label, the metadata lists exactly the labels
// present) and rendered with the default transfer function of the metadata: every present
// label is visible in its own colour, label 0 is transparent, and no pixel shows a label that is
// absent.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "core/split_voxel.h"
#include "db/database_reader.h"
#include "db/database_writer.h"
#include "io/value_kind_guess.h"
#include "io/volume_reader.h"
#include "merge/database_metadata.h"
#include "merge/octree_builder.h"
#include "render/renderer.h"
#include "tests/pipeline/test_volume.h"
#include "tests/render/label_tiles.h"

namespace svx::render {
namespace {

namespace fs = std::filesystem;
using svx::testing::LabelTiles;

struct Atlas {
  LabelTiles tiles;
  fs::path volume, db;
};

// Builds `volume` as svx-build does with its defaults, the kind guessed from the input.
fs::path build(const fs::path& volume, const fs::path& db, ValueKindGuess* guess_out = nullptr) {
  const auto reader = open_volume(volume.string());
  const ValueKindGuess guess = guess_value_kind(*reader);
  if (guess_out) *guess_out = guess;
  BuildConfig config;
  config.value_kind = guess.kind;
  DatabaseWriter writer(db, make_database_header(reader->info(), config), true);
  const BuildReport report = build_octree(*reader, config, writer);
  writer.put_metadata(make_database_metadata(config, report, volume.string()));
  writer.commit();
  return db;
}

// The sample value a label is stored as: the label itself (two's complement for i16).
uint16_t sample_of(int32_t label) {
  return uint16_t(label & 0xFFFF);
}

// The stored values of every level, against the tiles. Every stored value (F, B, grid value,
// constant) must be a label of the input, in its own value (no offset). Grid pyramids
// (`exact`) store each voxel's label itself at the leaves. Split voxels hold two labels and a
// plane, fitted over the cell and its overlap: at the corner where tiles meet, a cell's voxels
// may decode to a neighbour's label; returns the fraction of source-voxel centres (per level's
// cells) that decode to their own label.
double check_stored_values(const DatabaseReader& db, const LabelTiles& t, bool exact) {
  std::set<uint16_t> stored_labels;
  for (int32_t l : t.present()) stored_labels.insert(sample_of(l));
  const DatabaseHeader& h = db.header();
  const bool split = h.reconstruction == Reconstruction::kSplit;
  uint64_t samples = 0, right = 0;
  db.for_each_node([&](const NodeKey& k, const NodeSummary& s) {
    const int64_t node = h.node_width(k.depth), cell = node / h.brick_size;
    const auto split_brick = s.is_constant() || !split ? std::nullopt : db.split_brick(k);
    const auto grid_brick = s.is_constant() || split ? std::nullopt : db.grid_brick(k);
    ASSERT_TRUE(s.is_constant() || split_brick || grid_brick) << to_string(k);
    for (int z = 0; z < h.brick_size; ++z)
      for (int y = 0; y < h.brick_size; ++y)
        for (int x = 0; x < h.brick_size; ++x) {
          const int64_t vx = int64_t(k.x) * node + x * cell, vy = int64_t(k.y) * node + y * cell,
                        vz = int64_t(k.z) * node + z * cell;
          if (vx >= h.dims.x || vy >= h.dims.y || vz >= h.dims.z) continue;
          const uint16_t want = sample_of(t.at(vx, vy));
          std::vector<uint16_t> got;
          if (s.is_constant()) {
            got.push_back(s.min_value);
          } else if (grid_brick) {
            got.push_back(grid_brick->values()[grid_brick->index(x, y, z)]);
          } else {
            const SplitVoxel v = split_brick->voxel(split_brick->index(x, y, z));
            ASSERT_TRUE(stored_labels.count(v.front) && stored_labels.count(v.back))
                << to_string(k) << ": " << v.front << ", " << v.back << " are no labels";
            // The centres of the cell's source voxels, in block-local q in [-0.5, 0.5]^3.
            for (int64_t c = 0; c < cell * cell * cell; ++c) {
              const float qx = (float(c % cell) + 0.5f) / float(cell) - 0.5f,
                          qy = (float(c / cell % cell) + 0.5f) / float(cell) - 0.5f,
                          qz = (float(c / cell / cell) + 0.5f) / float(cell) - 0.5f;
              got.push_back(v.sharp_value(qx, qy, qz));
            }
          }
          for (uint16_t g : got) {
            ASSERT_TRUE(stored_labels.count(g)) << to_string(k) << ": " << g << " is no label";
            if (exact && k.depth + 1u == h.depth_count) {
              ASSERT_EQ(g, want) << to_string(k) << " cell " << x << "," << y << "," << z;
              ASSERT_EQ(h.source_value(g), double(t.at(vx, vy)));
            }
            ++samples;
            right += g == want ? 1 : 0;
          }
        }
  });
  EXPECT_GT(samples, 0u);
  return samples ? double(right) / double(samples) : 0.0;
}

// The pixel of a world point under `cam` (the inverse of CameraView::ray).
std::pair<int, int> project(const CameraView& cam, Float3 p) {
  const Float3 d = p - cam.eye;
  const float t = dot(d, cam.forward);
  const float u = dot(d, cam.right) / (t * dot(cam.right, cam.right));
  const float v = dot(d, cam.up) / (t * dot(cam.up, cam.up));
  return {int(std::floor((u + 1.0f) * 0.5f * float(cam.width))),
          int(std::floor((1.0f - v) * 0.5f * float(cam.height)))};
}

float colour_distance(const Rgba& p, const std::array<float, 3>& c) {
  return std::max({std::fabs(p.r - c[0]), std::fabs(p.g - c[1]), std::fabs(p.b - c[2])});
}

// Renders the database top-down at `level` (nullopt: the LOD cut) with the metadata's default
// transfer function and checks the picture label by label.
void expect_default_colours(const fs::path& db_path, const LabelTiles& t,
                            const std::vector<int32_t>& absent, std::optional<uint32_t> level) {
  Renderer r(db_path, {});
  const nlohmann::json meta = r.database().metadata();
  const TransferFunction tf = TransferFunction::from_json(meta["transfer_function"], "metadata");
  r.set_transfer_function(tf);
  std::map<uint32_t, std::array<float, 3>> colour;  // sample → default colour
  for (const auto& l : tf.labels) colour[l.value] = l.color;
  const Index3 d = t.dims();
  const float cx = float(d.x) / 2, cy = float(d.y) / 2;
  FrameSettings fs;
  fs.camera =
      make_camera({cx, cy, float(d.z) + 1.45f * float(d.x)}, {cx, cy, 0}, {0, 1, 0}, 40, 320, 320);
  fs.level = level;
  std::vector<Rgba> image;
  const FrameStats stats = r.render(fs, image);
  EXPECT_TRUE(stats.complete);
  EXPECT_FALSE(stats.cut.budget_limited);
  if (level) {
    EXPECT_EQ(stats.cut.max_depth, int(*level));
  }

  // Candidates a pixel could show: every present label and every absent one.
  std::vector<std::pair<int32_t, std::array<float, 3>>> candidates;
  for (int32_t l : t.present()) {
    if (l == 0) continue;
    ASSERT_TRUE(colour.count(sample_of(l))) << "label " << l << " has no entry";
    candidates.emplace_back(l, colour[sample_of(l)]);
  }
  for (int32_t l : absent) {
    EXPECT_FALSE(colour.count(sample_of(l))) << "absent label " << l << " has an entry";
    const auto rgb = label_colour(sample_of(l));
    candidates.emplace_back(l, std::array<float, 3>{float(rgb[0]), float(rgb[1]), float(rgb[2])});
  }
  const std::set<int32_t> present_set(t.labels.begin(), t.labels.end());
  std::map<int32_t, uint64_t> pixels_of;
  // Each pixel's nearest candidate colour (-1000 for transparent pixels).
  constexpr int kW = 320, kH = 320;
  constexpr float kTol = 2e-3f;
  std::vector<std::pair<int32_t, float>> match(image.size(), {-1000, 0.0f});
  uint64_t visible = 0;
  for (std::size_t i = 0; i < image.size(); ++i) {
    const Rgba& p = image[i];
    if (p.a < 1e-3f) continue;
    ASSERT_GT(p.a, 0.999f) << "a partly transparent pixel: opaque labels over nothing";
    ++visible;
    auto best = candidates.begin();
    for (auto c = candidates.begin(); c != candidates.end(); ++c)
      if (colour_distance(p, c->second) < colour_distance(p, best->second)) best = c;
    match[i] = {best->first, colour_distance(p, best->second)};
    if (match[i].second < kTol) {
      ASSERT_TRUE(present_set.count(best->first)) << "a pixel shows absent label " << best->first;
      ++pixels_of[best->first];
    }
  }
  // A ray that enters one tile a hair's breadth from its neighbour (perspective, at tile edges)
  // mixes the two: such a pixel must be a blend of two present labels seen next to it.
  auto colour_of = [&](int32_t l) {
    for (const auto& c : candidates)
      if (c.first == l) return c.second;
    return std::array<float, 3>{};
  };
  uint64_t blended = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const std::size_t i = std::size_t(y) * kW + std::size_t(x);
      if (match[i].first == -1000 || match[i].second < kTol) continue;
      std::set<int32_t> around;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int nx = x + dx, ny = y + dy;
          if (nx < 0 || ny < 0 || nx >= kW || ny >= kH) continue;
          const auto& m = match[std::size_t(ny) * kW + std::size_t(nx)];
          if (m.first != -1000 && m.second < kTol) around.insert(m.first);
        }
      bool explained = false;
      for (int32_t a : around)
        for (int32_t b : around) {
          const auto ca = colour_of(a), cb = colour_of(b);
          for (int step = 0; step <= 100 && !explained; ++step) {
            const float w = float(step) / 100.0f;
            const std::array<float, 3> mix{w * ca[0] + (1 - w) * cb[0], w * ca[1] + (1 - w) * cb[1],
                                           w * ca[2] + (1 - w) * cb[2]};
            explained = colour_distance(image[i], mix) < 0.01f;
          }
        }
      ASSERT_TRUE(explained) << "pixel " << x << "," << y
                             << " is no present label's colour nor a blend of its neighbours' "
                             << "(nearest: label " << match[i].first << ")";
      ++blended;
    }
  EXPECT_LT(blended, visible / 20) << "blends are rare: tile edges only";
  EXPECT_GT(visible, image.size() / 3);
  // Each tile's centre shows its own label; background tiles are see-through.
  for (int j = 0; j < t.grid; ++j)
    for (int i = 0; i < t.grid; ++i) {
      const int32_t l = t.tile_label(i, j);
      const auto [px, py] =
          project(fs.camera, {float(i * t.edge) + 0.5f * float(t.edge),
                              float(j * t.edge) + 0.5f * float(t.edge), float(d.z)});
      ASSERT_TRUE(px >= 0 && py >= 0 && px < 320 && py < 320);
      const Rgba& p = image[std::size_t(py) * 320 + std::size_t(px)];
      if (l == 0) {
        EXPECT_LT(p.a, 1e-3f) << "background tile " << i << "," << j;
      } else {
        EXPECT_GT(p.a, 0.999f) << "label " << l;
        EXPECT_LT(colour_distance(p, colour[sample_of(l)]), 2e-3f) << "label " << l;
      }
    }
  for (int32_t l : t.present())
    if (l != 0) {
      EXPECT_GT(pixels_of[l], 0u) << "label " << l << " is not visible";
    }
}

// Distinct colours: no two labels of the database within 0.02 of each other in any channel…
// measured as the largest channel difference.
void expect_distinct_colours(const TransferFunction& tf) {
  for (std::size_t a = 0; a < tf.labels.size(); ++a)
    for (std::size_t b = a + 1; b < tf.labels.size(); ++b) {
      float d = 0;
      for (int c = 0; c < 3; ++c)
        d = std::max(d, std::fabs(tf.labels[a].color[c] - tf.labels[b].color[c]));
      ASSERT_GT(d, 0.02f) << tf.labels[a].value << " and " << tf.labels[b].value;
    }
}

TEST(LabelVolume, SignedAtlasKeepsEveryLabelExactly) {
  const fs::path dir = svx::testing::fresh_temp_dir("label-i16");
  const LabelTiles t = svx::testing::atlas_i16();
  svx::testing::write_nifti(dir / "atlas.nii", t, true, 1002);
  ValueKindGuess guess;
  const fs::path db = build(dir / "atlas.nii", dir / "atlas.svxdb", &guess);
  EXPECT_EQ(guess.kind, ValueKind::kLabel);
  EXPECT_NE(guess.reason.find("1002"), std::string::npos) << guess.reason;

  const DatabaseReader reader(db);
  const DatabaseHeader& h = reader.header();
  EXPECT_EQ(h.format_minor, 2);
  EXPECT_EQ(h.value_kind, ValueKind::kLabel);
  EXPECT_EQ(h.source_type, VoxelType::kI16);
  EXPECT_EQ(h.value_bits, 16);
  EXPECT_EQ(h.value_offset, 0.0);
  EXPECT_TRUE(h.signed_labels());
  EXPECT_EQ(h.source_value(65535), -1.0);
  EXPECT_EQ(h.source_value(0), 0.0);
  // Split voxels: stored labels are the input's; the corners where tiles meet cost a few.
  const double split_right = check_stored_values(reader, t, false);
  EXPECT_GT(split_right, 0.97);
  std::printf("i16 atlas, split octree: %.4f of the voxel centres decode to their own label\n",
              split_right);
  // The nearest pyramid's leaves are the voxels: every label exactly as in the input.
  {
    const auto volume = open_volume((dir / "atlas.nii").string());
    BuildConfig config;
    config.value_kind = ValueKind::kLabel;
    config.reconstruction = Reconstruction::kNearest;
    DatabaseWriter writer(dir / "nearest.svxdb", make_database_header(volume->info(), config),
                          true);
    const BuildReport report = build_octree(*volume, config, writer);
    writer.put_metadata(make_database_metadata(config, report, "atlas.nii"));
    writer.commit();
    EXPECT_DOUBLE_EQ(check_stored_values(DatabaseReader(dir / "nearest.svxdb"), t, true), 1.0);
  }

  // The label set, in the input's own values, with exact voxel counts.
  const nlohmann::json meta = reader.metadata();
  const std::vector<int32_t> present = t.present();
  ASSERT_EQ(meta["labels"]["values"].get<std::vector<int32_t>>(), present);
  EXPECT_EQ(meta["labels"]["count"].get<std::size_t>(), present.size());
  std::map<int32_t, uint64_t> voxels;
  const Index3 d = t.dims();
  for (int64_t y = 0; y < d.y; ++y)
    for (int64_t x = 0; x < d.x; ++x) voxels[t.at(x, y)] += uint64_t(d.z);
  const auto counts = meta["labels"]["voxels"].get<std::vector<uint64_t>>();
  for (std::size_t i = 0; i < present.size(); ++i)
    EXPECT_EQ(counts[i], voxels[present[i]]) << present[i];

  const TransferFunction tf = TransferFunction::from_json(meta["transfer_function"], "metadata");
  ASSERT_EQ(tf.labels.size(), present.size());
  for (const auto& l : tf.labels) EXPECT_EQ(l.extinction > 0.0f, l.value != 0) << l.value;
  expect_distinct_colours(tf);
  EXPECT_EQ(meta["transfer_function"]["labels"].back()["label"], -1);  // sample 65535

  std::vector<int32_t> absent;
  for (int32_t v = 1; v <= 700; ++v)
    if (v % 7 == 0 || (v >= 300 && v <= 349)) absent.push_back(v);
  absent.push_back(-2);
  absent.push_back(701);
  expect_default_colours(db, t, absent, h.depth_count - 1u);  // the leaves
  expect_default_colours(db, t, absent, 0u);                  // the root level: 4-voxel cells
}

TEST(LabelVolume, SixteenBitAtlasAboveOneThousand) {
  const fs::path dir = svx::testing::fresh_temp_dir("label-u16");
  const LabelTiles t = svx::testing::atlas_u16();
  svx::testing::write_nrrd_u16((dir / "atlas.nrrd").string(), t);
  ValueKindGuess guess;
  const fs::path db = build(dir / "atlas.nrrd", dir / "atlas.svxdb", &guess);
  EXPECT_EQ(guess.kind, ValueKind::kLabel) << guess.reason;  // from the content alone

  const DatabaseReader reader(db);
  EXPECT_EQ(reader.header().value_offset, 0.0);
  EXPECT_FALSE(reader.header().signed_labels());
  EXPECT_GT(check_stored_values(reader, t, false), 0.97);
  const nlohmann::json meta = reader.metadata();
  EXPECT_EQ(meta["labels"]["values"].get<std::vector<int32_t>>(), t.present());
  const TransferFunction tf = TransferFunction::from_json(meta["transfer_function"], "metadata");
  EXPECT_EQ(tf.labels.size(), t.present().size());  // not one per 256-value bin
  expect_distinct_colours(tf);
  // Absent: the values between the labels, in the same 256-value bins as present ones.
  std::vector<int32_t> absent;
  for (int32_t v : t.labels)
    if (v != 0 && v != 65535) absent.insert(absent.end(), {v - 1, v + 1, v + 65});
  expect_default_colours(db, t, absent, std::nullopt);  // the default LOD cut
}

TEST(LabelVolume, NoisyScanIsGuessedIntensity) {
  const fs::path dir = svx::testing::fresh_temp_dir("label-guess");
  svx::testing::write_u8_volume(dir / "scan.raw", {48, 40, 20},
                                [](int64_t x, int64_t y, int64_t z) {
                                  return uint8_t((x * 37 + y * 11 + z * 101) ^ (x * y));
                                });
  VolumeOpenOptions o;
  o.dims = Index3{48, 40, 20};
  o.type = VoxelType::kU8;
  const auto scan = open_volume((dir / "scan.raw").string(), o);
  EXPECT_EQ(guess_value_kind(*scan).kind, ValueKind::kIntensity) << guess_value_kind(*scan).reason;
  svx::testing::write_u8_volume(
      dir / "blocks.raw", {48, 40, 20},
      [](int64_t x, int64_t y, int64_t) { return uint8_t((x / 16) * 3 + (y / 16)); });
  const auto blocks = open_volume((dir / "blocks.raw").string(), o);
  EXPECT_EQ(guess_value_kind(*blocks).kind, ValueKind::kLabel) << guess_value_kind(*blocks).reason;
  fs::copy_file(dir / "scan.raw", dir / "scan_seg.raw");
  const auto named = open_volume((dir / "scan_seg.raw").string(), o);
  const ValueKindGuess g = guess_value_kind(*named);
  EXPECT_EQ(g.kind, ValueKind::kLabel);
  EXPECT_NE(g.reason.find("seg"), std::string::npos) << g.reason;
}

}  // namespace
}  // namespace svx::render
