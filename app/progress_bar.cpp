#include "app/progress_bar.h"

#include <fmt/format.h>

#include <algorithm>

namespace svx::app {

ProgressBar::ProgressBar(uint64_t total, bool enabled, bool tty)
    : total_(std::max<uint64_t>(total, 1)),
      enabled_(enabled),
      tty_(tty),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void ProgressBar::update(uint64_t done, uint64_t resumed) {
  last_done_ = done;
  last_resumed_ = resumed;
  const auto now = std::chrono::steady_clock::now();
  const auto interval = tty_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(10000);
  if (now - last_draw_ < interval) return;
  last_draw_ = now;
  draw(done, resumed, false);
}

void ProgressBar::finish() {
  draw(last_done_, last_resumed_, true);
}

void ProgressBar::draw(uint64_t done, uint64_t resumed, bool final_line) {
  if (!enabled_) return;
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction = double(done) / double(total_);
  // The rate counts only work done now, not units found committed by a resumed run.
  const double rate = seconds > 0 ? double(done - std::min(done, resumed)) / seconds : 0.0;
  const double eta = rate > 0 ? double(total_ - std::min(total_, done)) / rate : 0.0;
  const std::string stats =
      fmt::format("{:5.1f}%  {:.1f} / {:.1f} Mvoxel  {:.1f} Mvoxel/s  ETA {:.0f} s{}",
                  100.0 * fraction, double(done) / 1e6, double(total_) / 1e6, rate / 1e6, eta,
                  resumed ? fmt::format("  ({:.1f} Mvoxel resumed)", double(resumed) / 1e6) : "");
  if (tty_) {
    constexpr int kWidth = 30;
    const int filled = int(fraction * kWidth);
    std::fprintf(stderr, "\r[%s%s] %s", std::string(std::size_t(filled), '#').c_str(),
                 std::string(std::size_t(kWidth - filled), '-').c_str(), stats.c_str());
    if (final_line) std::fprintf(stderr, "\n");
  } else {
    std::fprintf(stderr, "svx-build: %s\n", stats.c_str());
  }
  std::fflush(stderr);
}

}  // namespace svx::app
