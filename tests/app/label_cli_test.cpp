// Issue 11 as a user meets it on the command line: an int16 NIfTI atlas (labels −1, 0, 1 … 700
// with gaps, tests/render/label_tiles.h) built without --kind (the kind is guessed and said),
// its labels round-tripped exactly through `svx info --json`; two builds of it byte-identical
// and `svx diff` agreeing; a different build named by its first differing record; unknown
// --kind values refused; `svx-render --level K` drawing exactly one level; and svx-render
// refusing a transfer function for intensities on this label database (scene file or --tf).

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/render/label_tiles.h"
#include "tests/support/command.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;

using svx::testing::CommandResult;
using svx::testing::run;

const std::string kBin = std::string(SVX_BINARY_DIR) + "/app/";

fs::path temp_dir(const std::string& name) {
  return svx::testing::fresh_temp_dir("labels-" + name);
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

class LabelCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = temp_dir(::testing::UnitTest::GetInstance()->current_test_info()->name());
    tiles_ = svx::testing::atlas_i16();
    atlas_ = (dir_ / "atlas.nii").string();
    svx::testing::write_nifti(atlas_, tiles_, true, 1002);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  svx::testing::LabelTiles tiles_;
  std::string atlas_;
};

TEST_F(LabelCli, KindIsGuessedAndLabelsRoundTripThroughInfo) {
  const std::string db = (dir_ / "a.svxdb").string();
  const CommandResult build = run(kBin + "svx-build " + atlas_ + " -o " + db);
  ASSERT_EQ(build.exit_code, 0) << build.output;
  EXPECT_NE(build.output.find("value kind label (guessed: NIfTI intent_code 1002"),
            std::string::npos)
      << build.output;
  const CommandResult info = run(kBin + "svx info " + db + " --json --verify");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  const nlohmann::json j = nlohmann::json::parse(info.output);
  EXPECT_EQ(j["format_version"], "1.2");
  EXPECT_EQ(j["value_kind"], "label");
  EXPECT_EQ(j["metadata"]["labels"]["values"].get<std::vector<int32_t>>(), tiles_.present());
  EXPECT_EQ(j["metadata"]["transfer_function"]["labels"].size(), tiles_.present().size());
  const CommandResult text = run(kBin + "svx info " + db);
  EXPECT_NE(text.output.find("labels        559 present: -1, 0, 1, 2, 3, 4, 5, 6, … 699"),
            std::string::npos)
      << text.output;
  EXPECT_NE(text.output.find("svx diff"), std::string::npos)
      << "says how to compare: " << text.output;

  // --kind overrides the guess; unknown kinds are refused.
  const CommandResult forced =
      run(kBin + "svx-build " + atlas_ + " --kind intensity -o " + (dir_ / "i.svxdb").string());
  ASSERT_EQ(forced.exit_code, 0) << forced.output;
  EXPECT_NE(forced.output.find("value kind intensity (--kind)"), std::string::npos)
      << forced.output;
  const CommandResult bad =
      run(kBin + "svx-build " + atlas_ + " --kind labels2 -o " + (dir_ / "b.svxdb").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("--kind labels2: expected label, intensity or auto"), std::string::npos)
      << bad.output;
  EXPECT_FALSE(fs::exists(dir_ / "b.svxdb"));
}

TEST_F(LabelCli, EqualBuildsAreByteIdenticalAndDiffNamesTheFirstDifference) {
  const std::string a = (dir_ / "a.svxdb").string(), b = (dir_ / "b.svxdb").string(),
                    c = (dir_ / "c.svxdb").string();
  ASSERT_EQ(run(kBin + "svx-build -q " + atlas_ + " -o " + a).exit_code, 0);
  ASSERT_EQ(run(kBin + "svx-build -q --threads 1 " + atlas_ + " -o " + b).exit_code, 0);
  EXPECT_TRUE(bytes_of(a) == bytes_of(b)) << "two builds of one input differ in their bytes";
  const CommandResult same = run(kBin + "svx diff " + a + " " + b);
  EXPECT_EQ(same.exit_code, 0) << same.output;
  EXPECT_NE(same.output.find("hold the same"), std::string::npos) << same.output;

  ASSERT_EQ(run(kBin + "svx-build -q --overlap 0 " + atlas_ + " -o " + c).exit_code, 0);
  const CommandResult differ = run(kBin + "svx diff " + a + " " + c + " --json");
  EXPECT_EQ(differ.exit_code, 1) << differ.output;
  const nlohmann::json j = nlohmann::json::parse(differ.output.substr(differ.output.find('{')));
  EXPECT_FALSE(j["identical"].get<bool>());
  // Other planes (M = 0): the first brick in key order differs (and the header, the metadata).
  const std::string first = j["first_difference"].get<std::string>();
  EXPECT_EQ(first.rfind("brick ", 0), 0u) << first;
  EXPECT_NE(first.find("the values differ"), std::string::npos) << first;
  EXPECT_GE(j["differing_records"].get<int>(), 3) << j.dump();
}

TEST_F(LabelCli, RenderDrawsExactlyTheLevelAsked) {
  const std::string db = (dir_ / "a.svxdb").string();
  ASSERT_EQ(run(kBin + "svx-build -q " + atlas_ + " -o " + db).exit_code, 0);
  for (int level : {0, 1}) {
    const std::string base = (dir_ / "l").string() + std::to_string(level);
    const std::string png = base + ".png", stats = base + ".json";
    const CommandResult r = run(kBin + "svx-render -d " + db + " --level " + std::to_string(level) +
                                " --width 96 --height 72 -o " + png + " --stats " + stats);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    EXPECT_TRUE(fs::exists(png));
    const nlohmann::json j = nlohmann::json::parse(std::ifstream(stats));
    EXPECT_EQ(j["level"], level);
    EXPECT_EQ(j["frames"][0]["cut"]["max_depth"], level) << j.dump();
  }
  const CommandResult bad =
      run(kBin + "svx-render -d " + db + " --level 2 -o " + (dir_ / "x.png").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("--level 2: the database's levels are depths 0 (root) to 1 (leaves)"),
            std::string::npos)
      << bad.output;
}

TEST_F(LabelCli, RenderRefusesATransferFunctionOfTheOtherKind) {
  const std::string db = (dir_ / "a.svxdb").string();
  ASSERT_EQ(run(kBin + "svx-build -q " + atlas_ + " -o " + db).exit_code, 0);
  const fs::path scene = dir_ / "intensity.toml";
  std::ofstream(scene) << "database = \"" << db << "\"\n"
                       << "[transfer_function]\ntype = \"intensity\"\npoints = [\n"
                       << "  { value = 0, color = [0, 0, 0], extinction = 0.0 },\n"
                       << "  { value = 255, color = [1, 1, 1], extinction = 0.5 },\n]\n";
  const std::string out = " --width 32 --height 24 -o " + (dir_ / "x.png").string();
  const CommandResult from_scene = run(kBin + "svx-render " + scene.string() + out);
  EXPECT_EQ(from_scene.exit_code, 1) << from_scene.output;
  EXPECT_NE(from_scene.output.find(scene.string() +
                                   ": [transfer_function]: a transfer function "
                                   "for intensity data, but " +
                                   db + " holds label data"),
            std::string::npos)
      << from_scene.output;
  EXPECT_FALSE(fs::exists(dir_ / "x.png"));
  // The same table given with --tf: the file named.
  const CommandResult from_flag =
      run(kBin + "svx-render -d " + db + " --tf " + scene.string() + out);
  EXPECT_EQ(from_flag.exit_code, 1) << from_flag.output;
  EXPECT_NE(
      from_flag.output.find(scene.string() + ": a transfer function for intensity data, but " + db +
                            " holds label data"),
      std::string::npos)
      << from_flag.output;
  // The database's own (metadata) transfer function still renders.
  EXPECT_EQ(run(kBin + "svx-render -d " + db + out).exit_code, 0);
}

}  // namespace
