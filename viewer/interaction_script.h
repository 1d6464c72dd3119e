#pragma once
// `svx-view --script FILE`: interactions replayed for tests and demos (docs/VIEWER.md gives the
// format). One command a line, words separated by blanks, `#` starts a comment:
//
//   size W H                       window (and frame) size in pixels
//   camera orbit AZ EL DIST        absolute orbit about the volume centre: degrees, diagonals
//   camera look EX EY EZ LX LY LZ [FOV]   eye and look-at point in world units
//   camera reset                   the default view
//   orbit DAZ DEL                  rotate about the target, degrees
//   zoom F                         distance to the target divided by F
//   pan DX DY                      move the target by DX, DY view heights (right, up)
//   look DYAW DPITCH               fly-through: turn about the eye, degrees
//   fly FORWARD [RIGHT [UP]]       fly-through: move, in volume diagonals
//   camera_mode orbit|fly
//   tf point VALUE R G B EXT       intensity control point (set or insert)
//   tf remove VALUE                remove an intensity control point
//   tf label VALUE R G B [OPACITY] label colour (and opacity over one world unit)
//   tf opacity VALUE OPACITY
//   tf visible VALUE on|off
//   tf load PATH | tf save PATH    transfer-function files (.json or .toml)
//   tolerance PX                   LOD pixel tolerance
//   reconstruction split|nearest|trilinear
//   effects LIST                   comma list of shading,specular,fog,boundary, or none
//   ui on|off                      show or hide the ImGui panels
//   wait_for_bricks [SECONDS]      until the cut is resident and the frame is final (default 30)
//   frames N                       present N more frames
//   sleep MS
//   screenshot PATH                the rendered frame (never the UI), PNG, once it is settled
//   screenshot_window PATH         the window as shown, UI included (docs, demos)
//   stats PATH                     JSON: last frame's stats, loader counters, camera, settings
//   quit
//
// Parsing is separate from execution (viewer/viewer_app.cpp) so a bad script fails before a
// window opens, naming the line.

#include <filesystem>
#include <istream>
#include <string>
#include <vector>

namespace svx::viewer {

enum class CommandKind {
  kSize,
  kCameraOrbit,
  kCameraLook,
  kCameraReset,
  kOrbit,
  kZoom,
  kPan,
  kLook,
  kFly,
  kCameraMode,
  kTfPoint,
  kTfRemove,
  kTfLabel,
  kTfOpacity,
  kTfVisible,
  kTfLoad,
  kTfSave,
  kTolerance,
  kLevel,  // level K: exactly octree depth K (-1: the LOD cut)
  kReconstruction,
  kEffects,
  kUi,
  kWaitForBricks,
  kFrames,
  kSleep,
  kScreenshot,
  kScreenshotWindow,
  kStats,
  kQuit,
};

struct ScriptCommand {
  CommandKind kind;
  std::vector<double> numbers;  // numeric arguments, in order
  std::string text;             // path, mode name, effect list, on/off
  int line = 0;
  std::string source;  // "FILE:LINE" for messages
};

// Throws InputError naming `source`, the line and what was expected.
std::vector<ScriptCommand> parse_script(std::istream& in, const std::string& source);
std::vector<ScriptCommand> load_script(const std::filesystem::path& path);

}  // namespace svx::viewer
