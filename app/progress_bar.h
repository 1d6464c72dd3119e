#pragma once
// One progress display for the whole job on rank 0: a redrawn bar on a terminal (voxels done,
// rate, ETA), plain periodic lines otherwise (logs of batch jobs).

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace svx::app {

class ProgressBar {
 public:
  ProgressBar(uint64_t total, bool enabled, bool tty);
  // `done` in work units (grid samples); `resumed` of them were found already committed.
  void update(uint64_t done, uint64_t resumed);
  void finish();

 private:
  void draw(uint64_t done, uint64_t resumed, bool final_line);

  uint64_t total_;
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  uint64_t last_done_ = 0, last_resumed_ = 0;
};

}  // namespace svx::app
