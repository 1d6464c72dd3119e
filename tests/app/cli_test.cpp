// The programs as a user runs them: the main job on a real scan, a synthetic scene through the
// whole chain, and bad input that must fail with a clear message, a non-zero exit and no
// complete-looking output.

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/command.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;

using svx::testing::CommandResult;
using svx::testing::run;

const std::string kBin = std::string(SVX_BINARY_DIR) + "/app/";
const std::string kData = SVX_TEST_DATA_DIR;

fs::path temp_dir(const std::string& name) {
  return svx::testing::fresh_temp_dir("cli-" + name);
}

TEST(Cli, BuildsARealSegmentationAndVerifiesIt) {
  const fs::path dir = temp_dir("torso");
  const std::string db = (dir / "torso.svxdb").string();
  const CommandResult build =
      run(kBin + "svx-build " + kData + "/torsoLabel.nii.gz --kind label -q -o " + db +
          " --summary-json " + (dir / "summary.json").string());
  ASSERT_EQ(build.exit_code, 0) << build.output;
  ASSERT_TRUE(fs::exists(db));
  EXPECT_FALSE(fs::exists(db + ".partial"));
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  EXPECT_EQ(summary["voxels"].get<uint64_t>(), 384ull * 320 * 89);
  EXPECT_GT(summary["leaf_split_fraction"].get<double>(), 0.0);

  const CommandResult info = run(kBin + "svx info " + db + " --verify --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const nlohmann::json j = nlohmann::json::parse(info.output);
  EXPECT_EQ(j["dims"], nlohmann::json({384, 320, 89}));
  EXPECT_EQ(j["value_kind"], "label");
  EXPECT_EQ(j["depth_count"], 4);  // 64 · 2³ = 512 ≥ 384
  EXPECT_TRUE(j["verify"]["problems"].empty());
  EXPECT_EQ(j["levels"][0]["nodes"], 1);
  // Labels 0–11 are all present, so the default transfer function lists twelve entries.
  EXPECT_EQ(j["metadata"]["transfer_function"]["labels"].size(), 12u);
}

TEST(Cli, SynthesisedSceneThroughTheWholeChain) {
  const fs::path dir = temp_dir("synth");
  const std::string volume = (dir / "scene.nhdr").string(), db = (dir / "scene.svxdb").string();
  const CommandResult synth =
      run(kBin + "svx synth --preset intersecting --dims 96 --kind label -o " + volume);
  ASSERT_EQ(synth.exit_code, 0) << synth.output;
  EXPECT_TRUE(fs::exists(dir / "scene.scene.toml"));
  const CommandResult build = run(kBin + "svx-build " + volume + " --kind label -q -o " + db);
  ASSERT_EQ(build.exit_code, 0) << build.output;
  const CommandResult info = run(kBin + "svx info " + db + " --verify");
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("every record is sound"), std::string::npos) << info.output;
}

TEST(Cli, MissingInputNamesTheFile) {
  const fs::path dir = temp_dir("missing");
  const CommandResult r = run(kBin + "svx-build " + (dir / "nope.nii.gz").string() + " -o " +
                              (dir / "x.svxdb").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("nope.nii.gz"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "x.svxdb"));
  EXPECT_FALSE(fs::exists(dir / "x.svxdb.partial"));
}

TEST(Cli, RawVolumeOfTheWrongSizeIsRefused) {
  const fs::path dir = temp_dir("wrongsize");
  std::ofstream(dir / "v.raw", std::ios::binary) << std::string(1000, '\1');
  const CommandResult r = run(kBin + "svx-build " + (dir / "v.raw").string() +
                              " --dims 10,10,11 --type u8 -o " + (dir / "v.svxdb").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("v.raw"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1100"), std::string::npos) << "names the expected size: " << r.output;
  EXPECT_FALSE(fs::exists(dir / "v.svxdb"));
}

TEST(Cli, ExistingDatabaseIsKeptWithoutOverwrite) {
  const fs::path dir = temp_dir("keep");
  const std::string db = (dir / "d.svxdb").string();
  ASSERT_EQ(
      run(kBin + "svx-build " + kData + "/torsoLabel.nii.gz --kind label -q -o " + db).exit_code,
      0);
  const auto size = fs::file_size(db);
  const CommandResult again = run(kBin + "svx-build " + kData + "/bonsai.nii.gz -q -o " + db);
  EXPECT_EQ(again.exit_code, 1);
  EXPECT_NE(again.output.find("d.svxdb"), std::string::npos) << again.output;
  EXPECT_EQ(fs::file_size(db), size);
  EXPECT_EQ(run(kBin + "svx info " + db + " --verify").exit_code, 0);
}

TEST(Cli, BadConfigNamesFileLineAndKey) {
  const fs::path dir = temp_dir("config");
  std::ofstream(dir / "job.toml") << "input = \"x.nii\"\n[build]\nblock_width = \"two\"\n";
  const CommandResult r = run(kBin + "svx-build --config " + (dir / "job.toml").string() + " -o " +
                              (dir / "o.svxdb").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("job.toml:3:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("block_width"), std::string::npos) << r.output;
}

TEST(Cli, InvalidParametersAreRefusedBeforeAnyOutput) {
  const fs::path dir = temp_dir("params");
  const CommandResult r = run(kBin + "svx-build " + kData + "/bonsai.nii.gz --block-width 3 -o " +
                              (dir / "o.svxdb").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("block_width = 3"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "o.svxdb.partial"));
}

TEST(Cli, InfoDescribesEveryBundledVolume) {
  for (const char* name : {"bonsai.nii.gz", "frogtissue.mhd", "torsoLabel.nii.gz"}) {
    const CommandResult r = run(kBin + "svx info " + kData + "/" + name + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const nlohmann::json j = nlohmann::json::parse(r.output);
    EXPECT_EQ(j["type"], "u8") << name;
  }
}

// A Zarr v2 array written by hand (uncompressed chunks, the last ones partial): `svx info` names
// the format and the chunk grid, and svx-build builds it like any other volume.
TEST(Cli, InfoAndBuildReadAZarrArray) {
  const fs::path dir = temp_dir("zarr");
  const fs::path array = dir / "sphere.zarr";
  fs::create_directories(array);
  std::ofstream(array / ".zarray")
      << R"({"zarr_format": 2, "shape": [10, 12, 16], "chunks": [4, 8, 8],
    "dtype": "|u1", "compressor": null, "fill_value": 0, "order": "C", "filters": null})";
  for (int cz = 0; cz < 3; ++cz)
    for (int cy = 0; cy < 2; ++cy)
      for (int cx = 0; cx < 2; ++cx) {
        std::string chunk(4 * 8 * 8, '\0');
        for (int z = 0; z < 4; ++z)
          for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
              const int vx = cx * 8 + x - 8, vy = cy * 8 + y - 6, vz = cz * 4 + z - 5;
              chunk[std::size_t((z * 8 + y) * 8 + x)] =
                  vx * vx + vy * vy + vz * vz < 16 ? char(200) : char(10);
            }
        std::ofstream(
            array / (std::to_string(cz) + "." + std::to_string(cy) + "." + std::to_string(cx)),
            std::ios::binary)
            << chunk;
      }
  const CommandResult info = run(kBin + "svx info " + array.string() + " --json");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const nlohmann::json j = nlohmann::json::parse(info.output);
  EXPECT_EQ(j["format"], "zarr");
  EXPECT_EQ(j["dims"], nlohmann::json::parse("[16, 12, 10]"));
  EXPECT_NE(j["details"]["chunks"].get<std::string>().find("grid 3 x 2 x 2"), std::string::npos)
      << info.output;
  const CommandResult text = run(kBin + "svx info " + array.string());
  EXPECT_NE(text.output.find("zarr volume"), std::string::npos) << text.output;
  const std::string db = (dir / "sphere.svxdb").string();
  const CommandResult build =
      run(kBin + "svx-build " + array.string() + " --kind label -q -o " + db);
  EXPECT_EQ(build.exit_code, 0) << build.output;
  EXPECT_TRUE(fs::exists(db));
  fs::remove_all(dir);
}

}  // namespace
