#pragma once
// A process's read counters from /proc/<pid>/io: rchar (bytes its read calls returned, page cache
// or not) and read_bytes (bytes fetched from storage). svx-build reports the leaf level's reads
// per rank from them (merge/build_driver.cpp), its own and its readers' worker processes' alike.

#include <cstdint>

namespace svx {

struct ProcessIo {
  uint64_t rchar = 0;
  uint64_t read_bytes = 0;
  ProcessIo& operator+=(const ProcessIo& o) {
    rchar += o.rchar;
    read_bytes += o.read_bytes;
    return *this;
  }
};

// This process's counters; zeros where /proc/self/io cannot be read.
ProcessIo self_process_io();

}  // namespace svx
