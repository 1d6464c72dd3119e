// The script format of docs/VIEWER.md: every command parses to what it says, and a bad line
// fails before any window opens, naming the file and line.

#include "viewer/interaction_script.h"

#include <gtest/gtest.h>

#include <sstream>

#include "core/error.h"
#include "tests/support/error_of.h"

namespace {

using svx::viewer::CommandKind;

std::vector<svx::viewer::ScriptCommand> parse(const std::string& text) {
  std::istringstream in(text);
  return svx::viewer::parse_script(in, "s.txt");
}

std::string error_of(const std::string& text) {
  return svx::testing::error_of([&] { parse(text); });
}

TEST(InteractionScript, ParsesEveryCommand) {
  const auto c = parse(
      "# a demo\n"
      "size 320 240\n"
      "camera orbit 35 25 1.3   # trailing comment\n"
      "camera look 1 2 3 4 5 6 30\n"
      "camera reset\n"
      "orbit 10 -5\n"
      "zoom 1.5\n"
      "pan 0.1 0\n"
      "look 5 2\n"
      "fly 0.1 0 0.05\n"
      "camera_mode fly\n"
      "tf point 128 1 0.5 0 0.02\n"
      "tf remove 128\n"
      "tf label 3 1 0 1 0.5\n"
      "tf opacity 3 0.25\n"
      "tf visible 2 off\n"
      "tf load a.json\n"
      "tf save b.toml\n"
      "tolerance 2\n"
      "reconstruction trilinear\n"
      "effects shading,fog\n"
      "ui off\n"
      "\n"
      "wait_for_bricks\n"
      "wait_for_bricks 5\n"
      "frames 3\n"
      "sleep 100\n"
      "screenshot out.png\n"
      "screenshot_window w.png\n"
      "stats s.json\n"
      "quit\n");
  ASSERT_EQ(c.size(), 29u);
  EXPECT_EQ(c[0].kind, CommandKind::kSize);
  EXPECT_EQ(c[0].numbers, (std::vector<double>{320, 240}));
  EXPECT_EQ(c[0].line, 2);
  EXPECT_EQ(c[1].kind, CommandKind::kCameraOrbit);
  EXPECT_EQ(c[1].numbers, (std::vector<double>{35, 25, 1.3}));
  EXPECT_EQ(c[2].kind, CommandKind::kCameraLook);
  EXPECT_EQ(c[2].numbers.size(), 7u);
  EXPECT_EQ(c[3].kind, CommandKind::kCameraReset);
  EXPECT_EQ(c[4].kind, CommandKind::kOrbit);
  EXPECT_EQ(c[5].kind, CommandKind::kZoom);
  EXPECT_EQ(c[6].kind, CommandKind::kPan);
  EXPECT_EQ(c[7].kind, CommandKind::kLook);
  EXPECT_EQ(c[8].kind, CommandKind::kFly);
  EXPECT_EQ(c[8].numbers.size(), 3u);
  EXPECT_EQ(c[9].text, "fly");
  EXPECT_EQ(c[10].kind, CommandKind::kTfPoint);
  EXPECT_EQ(c[10].numbers, (std::vector<double>{128, 1, 0.5, 0, 0.02}));
  EXPECT_EQ(c[11].kind, CommandKind::kTfRemove);
  EXPECT_EQ(c[12].kind, CommandKind::kTfLabel);
  EXPECT_EQ(c[12].numbers.size(), 5u);
  EXPECT_EQ(c[13].kind, CommandKind::kTfOpacity);
  EXPECT_EQ(c[14].kind, CommandKind::kTfVisible);
  EXPECT_EQ(c[14].numbers, (std::vector<double>{2, 0}));
  EXPECT_EQ(c[15].kind, CommandKind::kTfLoad);
  EXPECT_EQ(c[15].text, "a.json");
  EXPECT_EQ(c[16].kind, CommandKind::kTfSave);
  EXPECT_EQ(c[17].kind, CommandKind::kTolerance);
  EXPECT_EQ(c[18].text, "trilinear");
  EXPECT_EQ(c[19].text, "shading,fog");
  EXPECT_EQ(c[20].numbers, (std::vector<double>{0}));
  EXPECT_EQ(c[21].kind, CommandKind::kWaitForBricks);
  EXPECT_EQ(c[21].numbers, (std::vector<double>{30}));  // the default timeout
  EXPECT_EQ(c[22].numbers, (std::vector<double>{5}));
  EXPECT_EQ(c[23].kind, CommandKind::kFrames);
  EXPECT_EQ(c[24].kind, CommandKind::kSleep);
  EXPECT_EQ(c[25].kind, CommandKind::kScreenshot);
  EXPECT_EQ(c[25].text, "out.png");
  EXPECT_EQ(c[26].kind, CommandKind::kScreenshotWindow);
  EXPECT_EQ(c[27].kind, CommandKind::kStats);
  EXPECT_EQ(c[28].kind, CommandKind::kQuit);
  EXPECT_EQ(c[28].line, 31);
  EXPECT_EQ(c[28].source, "s.txt:31");
}

TEST(InteractionScript, LevelIsADepthOrTheLodCut) {
  const auto c = parse("level 2\nlevel -1\nlevel 0\n");
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].kind, CommandKind::kLevel);
  EXPECT_EQ(c[0].numbers, (std::vector<double>{2}));
  EXPECT_EQ(c[1].numbers, (std::vector<double>{-1}));
  const std::string fraction = error_of("level 1.5\n");
  EXPECT_NE(fraction.find("s.txt:1: level must be an octree depth"), std::string::npos) << fraction;
  EXPECT_NE(error_of("level -2\n").find("level must be"), std::string::npos);
  EXPECT_NE(error_of("level\n").find("s.txt:1:"), std::string::npos);
}

TEST(InteractionScript, BadLinesNameFileAndLine) {
  EXPECT_NE(error_of("quit\nwobble 3\n").find("s.txt:2: unknown command 'wobble'"),
            std::string::npos);
  EXPECT_NE(error_of("orbit 10\n").find("s.txt:1: 'orbit' takes 2 argument(s), got 1"),
            std::string::npos);
  EXPECT_NE(error_of("zoom x\n").find("'x' is not a number"), std::string::npos);
  EXPECT_NE(error_of("zoom 0\n").find("zoom factor must be positive"), std::string::npos);
  EXPECT_NE(error_of("tf visible 2 maybe\n").find("expected on or off"), std::string::npos);
  EXPECT_NE(error_of("tf label 2.5 1 1 1\n").find("integer 0..65535"), std::string::npos);
  // NaN compares false both ways: refused too, never converted (UB before).
  EXPECT_NE(error_of("tf label nan 1 1 1\n").find("integer 0..65535"), std::string::npos);
  EXPECT_NE(error_of("reconstruction cubic\n").find("split, nearest or trilinear"),
            std::string::npos);
  EXPECT_NE(error_of("camera spin\n").find("unknown 'camera spin'"), std::string::npos);
  EXPECT_NE(error_of("size 0 10\n").find("1..16384"), std::string::npos);
}

}  // namespace
