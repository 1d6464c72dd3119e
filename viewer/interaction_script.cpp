#include "viewer/interaction_script.h"

#include <fmt/format.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "render/render_names.h"

namespace svx::viewer {
namespace {

struct Parser {
  std::vector<std::string> words;
  std::string where;

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(fmt::format("{}: {}", where, what));
  }

  double number(std::size_t i) const {
    if (i >= words.size()) fail(fmt::format("'{}' needs more arguments", words[0]));
    const std::string& w = words[i];
    double v = 0.0;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec != std::errc() || end != w.data() + w.size())
      fail(fmt::format("'{}' is not a number", w));
    return v;
  }
  std::string word(std::size_t i) const {
    if (i >= words.size()) fail(fmt::format("'{}' needs more arguments", words[0]));
    return words[i];
  }
  // Exactly `lo`..`hi` words after the command name(s) starting at `first`.
  void arity(std::size_t first, std::size_t lo, std::size_t hi) const {
    const std::size_t n = words.size() - first;
    if (n < lo || n > hi) {
      std::string name = words[0];
      if (first > 1) name += " " + words[1];
      fail(lo == hi ? fmt::format("'{}' takes {} argument(s), got {}", name, lo, n)
                    : fmt::format("'{}' takes {} to {} arguments, got {}", name, lo, hi, n));
    }
  }
  std::vector<double> numbers(std::size_t first) const {
    std::vector<double> v;
    for (std::size_t i = first; i < words.size(); ++i) v.push_back(number(i));
    return v;
  }
};

bool on_off(const Parser& p, const std::string& w) {
  if (w == "on" || w == "true" || w == "1") return true;
  if (w == "off" || w == "false" || w == "0") return false;
  p.fail(fmt::format("expected on or off, got '{}'", w));
}

// What follows a command's name: numbers, one word, or an on/off switch (with a label value
// before it for `tf visible`).
enum class Args { kNumbers, kWord, kSwitch, kLabelSwitch };

struct CommandSpec {
  const char* group;  // first word of two-word commands ("camera orbit"), else nullptr
  const char* name;
  CommandKind kind;
  Args args;
  std::size_t lo, hi;  // argument count
};

constexpr CommandSpec kCommands[] = {
    {nullptr, "size", CommandKind::kSize, Args::kNumbers, 2, 2},
    {"camera", "orbit", CommandKind::kCameraOrbit, Args::kNumbers, 3, 3},
    {"camera", "look", CommandKind::kCameraLook, Args::kNumbers, 6, 7},
    {"camera", "reset", CommandKind::kCameraReset, Args::kNumbers, 0, 0},
    {nullptr, "orbit", CommandKind::kOrbit, Args::kNumbers, 2, 2},
    {nullptr, "zoom", CommandKind::kZoom, Args::kNumbers, 1, 1},
    {nullptr, "pan", CommandKind::kPan, Args::kNumbers, 2, 2},
    {nullptr, "look", CommandKind::kLook, Args::kNumbers, 2, 2},
    {nullptr, "fly", CommandKind::kFly, Args::kNumbers, 1, 3},
    {nullptr, "camera_mode", CommandKind::kCameraMode, Args::kWord, 1, 1},
    {"tf", "point", CommandKind::kTfPoint, Args::kNumbers, 5, 5},
    {"tf", "remove", CommandKind::kTfRemove, Args::kNumbers, 1, 1},
    {"tf", "label", CommandKind::kTfLabel, Args::kNumbers, 4, 5},
    {"tf", "opacity", CommandKind::kTfOpacity, Args::kNumbers, 2, 2},
    {"tf", "visible", CommandKind::kTfVisible, Args::kLabelSwitch, 2, 2},
    {"tf", "load", CommandKind::kTfLoad, Args::kWord, 1, 1},
    {"tf", "save", CommandKind::kTfSave, Args::kWord, 1, 1},
    {nullptr, "tolerance", CommandKind::kTolerance, Args::kNumbers, 1, 1},
    {nullptr, "level", CommandKind::kLevel, Args::kNumbers, 1, 1},
    {nullptr, "reconstruction", CommandKind::kReconstruction, Args::kWord, 1, 1},
    {nullptr, "effects", CommandKind::kEffects, Args::kWord, 1, 1},
    {nullptr, "ui", CommandKind::kUi, Args::kSwitch, 1, 1},
    {nullptr, "wait_for_bricks", CommandKind::kWaitForBricks, Args::kNumbers, 0, 1},
    {nullptr, "frames", CommandKind::kFrames, Args::kNumbers, 1, 1},
    {nullptr, "sleep", CommandKind::kSleep, Args::kNumbers, 1, 1},
    {nullptr, "screenshot", CommandKind::kScreenshot, Args::kWord, 1, 1},
    {nullptr, "screenshot_window", CommandKind::kScreenshotWindow, Args::kWord, 1, 1},
    {nullptr, "stats", CommandKind::kStats, Args::kWord, 1, 1},
    {nullptr, "quit", CommandKind::kQuit, Args::kNumbers, 0, 0},
};

const CommandSpec& find_command(const Parser& p) {
  const std::string& first = p.words[0];
  bool group = false;
  std::string members;
  for (const CommandSpec& c : kCommands) {
    if (c.group == nullptr) {
      if (first == c.name) return c;
    } else if (first == c.group) {
      group = true;
      if (p.word(1) == c.name) return c;
      members += (members.empty() ? "" : ", ") + std::string(c.name);
    }
  }
  if (group) p.fail(fmt::format("unknown '{} {}' ({})", first, p.words[1], members));
  p.fail(fmt::format("unknown command '{}' (docs/VIEWER.md lists them)", first));
}

// The checks beyond the argument count.
void validate(const Parser& p, ScriptCommand& c) {
  const std::vector<double>& n = c.numbers;
  switch (c.kind) {
    case CommandKind::kSize:
      if (n[0] < 1 || n[1] < 1 || n[0] > 16384 || n[1] > 16384)
        p.fail("size must be 1..16384 pixels");
      break;
    case CommandKind::kCameraOrbit:
      if (!(n[2] > 0)) p.fail("camera orbit distance must be positive");
      break;
    case CommandKind::kZoom:
      if (!(n[0] > 0)) p.fail("zoom factor must be positive");
      break;
    case CommandKind::kTolerance:
      if (!(n[0] > 0)) p.fail("tolerance must be positive");
      break;
    case CommandKind::kLevel:
      if (n[0] != std::floor(n[0]) || n[0] < -1 || n[0] > 31)
        p.fail("level must be an octree depth 0..31, or -1 for the LOD cut");
      break;
    case CommandKind::kCameraMode:
      if (c.text != "orbit" && c.text != "fly") p.fail("camera_mode must be orbit or fly");
      break;
    case CommandKind::kReconstruction:
      try {
        render::parse_mode(c.text, "reconstruction");
      } catch (const InputError& e) {
        p.fail(e.what());
      }
      break;
    case CommandKind::kTfLabel:
    case CommandKind::kTfOpacity:
    case CommandKind::kTfVisible:
      if (!(n[0] >= 0 && n[0] <= 65535) || n[0] != std::floor(n[0]))  // NaN fails too
        p.fail("a label value must be an integer 0..65535");
      break;
    case CommandKind::kWaitForBricks:
      if (n.empty()) c.numbers = {30.0};  // seconds
      break;
    default:
      break;
  }
}

ScriptCommand parse_line(const Parser& p) {
  const CommandSpec& spec = find_command(p);
  const std::size_t first = spec.group == nullptr ? 1 : 2;  // index of the first argument
  p.arity(first, spec.lo, spec.hi);
  ScriptCommand c{spec.kind, {}, {}, 0, p.where};
  switch (spec.args) {
    case Args::kNumbers:
      c.numbers = p.numbers(first);
      break;
    case Args::kWord:
      c.text = p.word(first);
      break;
    case Args::kSwitch:
      c.numbers = {on_off(p, p.word(first)) ? 1.0 : 0.0};
      break;
    case Args::kLabelSwitch:
      c.numbers = {p.number(first), on_off(p, p.word(first + 1)) ? 1.0 : 0.0};
      break;
  }
  validate(p, c);
  return c;
}

}  // namespace

std::vector<ScriptCommand> parse_script(std::istream& in, const std::string& source) {
  std::vector<ScriptCommand> out;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    Parser p;
    std::istringstream words(line);
    for (std::string w; words >> w;) p.words.push_back(w);
    if (p.words.empty()) continue;
    p.where = fmt::format("{}:{}", source, number);
    ScriptCommand c = parse_line(p);
    c.line = number;
    out.push_back(std::move(c));
  }
  return out;
}

std::vector<ScriptCommand> load_script(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(describe_errno(path.string(), "cannot open script", errno));
  return parse_script(in, path.string());
}

}  // namespace svx::viewer
