#pragma once
// What the tests that run the real svx-view program share (tests/viewer/window_test.cpp,
// tests/viewer/headless_test.cpp): the programs' folder, running a command, PNG reading and
// image differences.

#include <png.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/support/command.h"

namespace svx::viewer::testing {

// The programs under test: the build tree's, or SVX_TEST_BINARY_DIR's (a packaged copy on a
// machine without the build tree, bench/gpu_viewer.sh, bench/gpu_workstation.sh).
inline const std::string& bin() {
  static const std::string dir = [] {
    const char* packaged = std::getenv("SVX_TEST_BINARY_DIR");
    return std::string(packaged != nullptr ? packaged : SVX_BINARY_DIR) + "/app/";
  }();
  return dir;
}

using Result = svx::testing::CommandResult;
using svx::testing::run;

struct Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
};

inline Image read_png(const std::filesystem::path& p) {
  Image img;
  png_image pi{};
  pi.version = PNG_IMAGE_VERSION;
  if (png_image_begin_read_from_file(&pi, p.c_str()) == 0) return img;
  pi.format = PNG_FORMAT_RGB;
  img.width = int(pi.width);
  img.height = int(pi.height);
  img.rgb.resize(PNG_IMAGE_SIZE(pi));
  if (png_image_finish_read(&pi, nullptr, img.rgb.data(), 0, nullptr) == 0) img = {};
  return img;
}

struct Diff {
  int max = 0;
  std::size_t pixels = 0;  // pixels with any channel different
};

inline Diff diff(const Image& a, const Image& b) {
  Diff d;
  for (std::size_t i = 0; i + 2 < std::min(a.rgb.size(), b.rgb.size()); i += 3) {
    int m = 0;
    for (int c = 0; c < 3; ++c)
      m = std::max(m, std::abs(int(a.rgb[i + std::size_t(c)]) - int(b.rgb[i + std::size_t(c)])));
    d.max = std::max(d.max, m);
    d.pixels += m > 0 ? 1 : 0;
  }
  return d;
}

}  // namespace svx::viewer::testing
