#include "viewer/interaction_script.h"

#include <fmt/format.h>

#include <cerrno>
#include <charconv>
#include <fstream>
#include <sstream>

#include "core/error.h"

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

ScriptCommand parse_line(const Parser& p) {
  ScriptCommand c{CommandKind::kQuit, {}, {}, 0, p.where};
  const std::string& cmd = p.words[0];
  auto simple = [&](CommandKind k, std::size_t lo, std::size_t hi) {
    p.arity(1, lo, hi);
    c.kind = k;
    c.numbers = p.numbers(1);
  };
  if (cmd == "size") {
    simple(CommandKind::kSize, 2, 2);
    if (c.numbers[0] < 1 || c.numbers[1] < 1 || c.numbers[0] > 16384 || c.numbers[1] > 16384)
      p.fail("size must be 1..16384 pixels");
  } else if (cmd == "camera") {
    const std::string sub = p.word(1);
    if (sub == "orbit") {
      p.arity(2, 3, 3);
      c.kind = CommandKind::kCameraOrbit;
      c.numbers = p.numbers(2);
      if (!(c.numbers[2] > 0)) p.fail("camera orbit distance must be positive");
    } else if (sub == "look") {
      p.arity(2, 6, 7);
      c.kind = CommandKind::kCameraLook;
      c.numbers = p.numbers(2);
    } else if (sub == "reset") {
      p.arity(2, 0, 0);
      c.kind = CommandKind::kCameraReset;
    } else {
      p.fail(fmt::format("unknown 'camera {}' (orbit, look, reset)", sub));
    }
  } else if (cmd == "orbit") {
    simple(CommandKind::kOrbit, 2, 2);
  } else if (cmd == "zoom") {
    simple(CommandKind::kZoom, 1, 1);
    if (!(c.numbers[0] > 0)) p.fail("zoom factor must be positive");
  } else if (cmd == "pan") {
    simple(CommandKind::kPan, 2, 2);
  } else if (cmd == "look") {
    simple(CommandKind::kLook, 2, 2);
  } else if (cmd == "fly") {
    simple(CommandKind::kFly, 1, 3);
  } else if (cmd == "camera_mode") {
    p.arity(1, 1, 1);
    c.kind = CommandKind::kCameraMode;
    c.text = p.word(1);
    if (c.text != "orbit" && c.text != "fly") p.fail("camera_mode must be orbit or fly");
  } else if (cmd == "tf") {
    const std::string sub = p.word(1);
    if (sub == "point") {
      p.arity(2, 5, 5);
      c.kind = CommandKind::kTfPoint;
      c.numbers = p.numbers(2);
    } else if (sub == "remove") {
      p.arity(2, 1, 1);
      c.kind = CommandKind::kTfRemove;
      c.numbers = p.numbers(2);
    } else if (sub == "label") {
      p.arity(2, 4, 5);
      c.kind = CommandKind::kTfLabel;
      c.numbers = p.numbers(2);
    } else if (sub == "opacity") {
      p.arity(2, 2, 2);
      c.kind = CommandKind::kTfOpacity;
      c.numbers = p.numbers(2);
    } else if (sub == "visible") {
      p.arity(2, 2, 2);
      c.kind = CommandKind::kTfVisible;
      c.numbers = {p.number(2), on_off(p, p.word(3)) ? 1.0 : 0.0};
    } else if (sub == "load" || sub == "save") {
      p.arity(2, 1, 1);
      c.kind = sub == "load" ? CommandKind::kTfLoad : CommandKind::kTfSave;
      c.text = p.word(2);
    } else {
      p.fail(
          fmt::format("unknown 'tf {}' (point, remove, label, opacity, visible, load, save)", sub));
    }
    if (c.kind == CommandKind::kTfLabel || c.kind == CommandKind::kTfOpacity ||
        c.kind == CommandKind::kTfVisible) {
      const double v = c.numbers[0];
      if (v < 0 || v > 65535 || v != double(int64_t(v)))
        p.fail("a label value must be an integer 0..65535");
    }
  } else if (cmd == "tolerance") {
    simple(CommandKind::kTolerance, 1, 1);
    if (!(c.numbers[0] > 0)) p.fail("tolerance must be positive");
  } else if (cmd == "reconstruction") {
    p.arity(1, 1, 1);
    c.kind = CommandKind::kReconstruction;
    c.text = p.word(1);
    if (c.text != "split" && c.text != "nearest" && c.text != "trilinear" && c.text != "linear")
      p.fail("reconstruction must be split, nearest or trilinear");
  } else if (cmd == "effects") {
    p.arity(1, 1, 1);
    c.kind = CommandKind::kEffects;
    c.text = p.word(1);
  } else if (cmd == "ui") {
    p.arity(1, 1, 1);
    c.kind = CommandKind::kUi;
    c.numbers = {on_off(p, p.word(1)) ? 1.0 : 0.0};
  } else if (cmd == "wait_for_bricks") {
    simple(CommandKind::kWaitForBricks, 0, 1);
    if (c.numbers.empty()) c.numbers = {30.0};
  } else if (cmd == "frames") {
    simple(CommandKind::kFrames, 1, 1);
  } else if (cmd == "sleep") {
    simple(CommandKind::kSleep, 1, 1);
  } else if (cmd == "screenshot" || cmd == "screenshot_window" || cmd == "stats") {
    p.arity(1, 1, 1);
    c.kind = cmd == "screenshot"          ? CommandKind::kScreenshot
             : cmd == "screenshot_window" ? CommandKind::kScreenshotWindow
                                          : CommandKind::kStats;
    c.text = p.word(1);
  } else if (cmd == "quit") {
    p.arity(1, 0, 0);
    c.kind = CommandKind::kQuit;
  } else {
    p.fail(fmt::format("unknown command '{}' (docs/VIEWER.md lists them)", cmd));
  }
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
