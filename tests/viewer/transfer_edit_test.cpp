// Transfer-function edits and files: points stay sorted, label opacity converts as the scene
// files define it (τ = −ln(1 − o) over one world unit), and both file forms read back as the
// renderer's own parsers (TransferFunction::from_json, load_settings_file) see them.

#include "viewer/transfer_edit.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "render/settings_file.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using svx::render::TransferFunction;
using namespace svx::viewer;

fs::path temp_dir() {
  return svx::testing::fresh_temp_dir("viewer-tf");
}

TransferFunction intensity() {
  TransferFunction tf;
  tf.kind = svx::ValueKind::kIntensity;
  set_point(tf, 200, {1, 1, 1}, 0.5f);
  set_point(tf, 10, {0, 0, 1}, 0.0f);
  set_point(tf, 100, {1, 0, 0}, 0.1f);
  return tf;
}

TEST(TransferEdit, PointsInsertSortedAndReplaceAtTheSameValue) {
  TransferFunction tf = intensity();
  ASSERT_EQ(tf.points.size(), 3u);
  EXPECT_EQ(tf.points[0].value, 10);
  EXPECT_EQ(tf.points[1].value, 100);
  EXPECT_EQ(tf.points[2].value, 200);
  set_point(tf, 100, {0, 1, 0}, 0.25f);
  ASSERT_EQ(tf.points.size(), 3u);
  EXPECT_EQ(tf.points[1].color[1], 1.0f);
  EXPECT_EQ(tf.points[1].extinction, 0.25f);
  EXPECT_TRUE(remove_point(tf, 100));
  EXPECT_FALSE(remove_point(tf, 100));
  EXPECT_TRUE(remove_point(tf, 10));
  EXPECT_FALSE(remove_point(tf, 200));  // the last point stays
  // The evaluated table sees an inserted point at once.
  TransferFunction t2 = intensity();
  const svx::render::TransferTable before(t2, 8);
  set_point(t2, 150, {0, 1, 0}, 2.0f);
  const svx::render::TransferTable after(t2, 8);
  EXPECT_NEAR(before.entries()[150].a, 0.1f + 0.4f * 0.5f, 1e-6f);
  EXPECT_EQ(after.entries()[150].a, 2.0f);
  EXPECT_EQ(after.entries()[150].g, 1.0f);
}

TEST(TransferEdit, LabelOpacityIsTheSceneFilesDefinition) {
  EXPECT_NEAR(extinction_of_opacity(0.5f), std::log(2.0f), 1e-6f);
  EXPECT_EQ(extinction_of_opacity(1.0f), svx::render::kOpaqueExtinction);
  EXPECT_EQ(extinction_of_opacity(0.0f), 0.0f);
  for (float o : {0.01f, 0.3f, 0.9f, 0.999f})
    EXPECT_NEAR(opacity_of_extinction(extinction_of_opacity(o)), o, 1e-5f);
  // As the renderer's own parser reads `opacity` over opacity_length 1.
  const auto parsed = TransferFunction::from_json(
      nlohmann::json::parse(
          R"({"type":"label","labels":[{"value":3,"color":[1,0,0],"opacity":0.3}]})"),
      "t");
  EXPECT_NEAR(parsed.labels[0].extinction, extinction_of_opacity(0.3f), 1e-6f);
}

TEST(TransferEdit, LabelEditsAddEntriesOnlyWhenAbsent) {
  TransferFunction tf;
  tf.kind = svx::ValueKind::kLabel;
  set_label_color(tf, 5, {1, 0, 1});
  set_label_opacity(tf, 2, 0.5f);
  set_label_visible(tf, 5, false);
  ASSERT_EQ(tf.labels.size(), 2u);
  EXPECT_EQ(tf.labels[0].value, 2u);  // sorted by value
  EXPECT_EQ(tf.labels[1].value, 5u);
  EXPECT_FALSE(tf.labels[1].visible);
  EXPECT_EQ(tf.labels[1].extinction, 0.0f);  // a new entry is transparent until given opacity
  const svx::render::TransferTable table(tf, 8);
  EXPECT_FALSE(table.visible(5u));
  EXPECT_TRUE(table.visible(2u));
}

TEST(TransferEdit, FilesRoundTripThroughTheRenderersParsers) {
  const fs::path dir = temp_dir();
  TransferFunction labels;
  labels.kind = svx::ValueKind::kLabel;
  set_label_color(labels, 1, {0.9f, 0.35f, 0.25f});
  set_label_opacity(labels, 1, 0.08f);
  set_label_color(labels, 6, {0.3f, 0.9f, 0.9f});
  set_label_opacity(labels, 6, 1.0f);
  set_label_visible(labels, 6, false);
  for (const TransferFunction& tf : {labels, intensity()}) {
    for (const char* name : {"tf.json", "tf.toml"}) {
      save_transfer_function(dir / name, tf);
      const TransferFunction back = load_transfer_function(dir / name);
      EXPECT_EQ(back.to_json(), tf.to_json()) << name;
    }
    // The TOML form is a scene file's table: load_settings_file reads it as such.
    const auto settings = svx::render::load_settings_file(dir / "tf.toml");
    ASSERT_TRUE(settings.transfer.inline_tf.has_value());
    EXPECT_EQ(settings.transfer.inline_tf->to_json(), tf.to_json());
  }
  // A JSON object holding `transfer_function` (the metadata) loads too.
  {
    std::ofstream(dir / "meta.json")
        << nlohmann::json{{"transfer_function", labels.to_json()}}.dump();
  }
  EXPECT_EQ(load_transfer_function(dir / "meta.json").to_json(), labels.to_json());
  std::ofstream(dir / "bad.json") << "{ nope";
  EXPECT_THROW(load_transfer_function(dir / "bad.json"), svx::InputError);
  EXPECT_THROW(load_transfer_function(dir / "missing.json"), svx::InputError);
  fs::remove_all(dir);
}

TEST(TransferEdit, HistogramFromMetadata) {
  const auto j =
      nlohmann::json::parse(R"({"histogram":{"bins":4,"bin_width":256,"counts":[1,0,7,3]}})");
  const auto h = histogram_from_metadata(j);
  ASSERT_TRUE(h.has_value());
  EXPECT_EQ(h->bin_width, 256.0);
  EXPECT_EQ(h->counts, (std::vector<uint64_t>{1, 0, 7, 3}));
  EXPECT_FALSE(histogram_from_metadata(nlohmann::json::object()).has_value());
}

}  // namespace
