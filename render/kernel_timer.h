#pragma once
// Wall time per named kernel (or CPU loop), accumulated over launches: what the stats JSON and
// the benchmarks report per kernel. C++17 (the CUDA backend records into it too).

#include <map>
#include <string>

namespace svx::render {

struct KernelTime {
  double seconds = 0.0;  // total
  double last = 0.0;     // most recent launch
  unsigned long long launches = 0;
};

class KernelTimer {
 public:
  void record(const std::string& name, double seconds) {
    KernelTime& k = times_[name];
    k.seconds += seconds;
    k.last = seconds;
    ++k.launches;
  }
  const std::map<std::string, KernelTime>& times() const { return times_; }

 private:
  std::map<std::string, KernelTime> times_;
};

}  // namespace svx::render
